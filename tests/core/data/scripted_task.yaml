# A task made of tracer_bt.testing doubles: runs without a simulator (--backend fake).
tree: scripted_task
description: Ask the object, gate on it, move an arm, then a feedback loop until folded.
task: {object: towel, success: final_fold}
blackboard:
  category: {type: str, default: null, enum: [towel, tissue]}
  folded: {type: str, default: null, enum: ["yes", "no"]}
root:
  sequence:
    name: TA-CoT
    memory: true
    children:
      - layer:
          kind: type
          name: type layer
          children:
            - ask: {name: ask category, question: Which object is this?, answers: [towel, tissue], key: category}
      - layer:
          kind: structure
          name: structure layer
          composite: selector
          children:
            - gate:
                name: tissue?
                condition: category == "tissue"
                branch: {skill: {name: pull out, skill: scripted, params: {ticks: 2}}}
            - gate:
                name: towel?
                condition: category == "towel"
                branch: {skill: {name: move arm, skill: fake_move, params: {arm: left, q: [0.6, 0, 0, 0, 0, 0]}}}
      - layer:
          kind: attribute
          name: attribute layer
          children:
            - feedback:
                name: fold
                max_attempts: 3
                verify:
                  sequence:
                    name: verify folded
                    memory: true
                    children:
                      - ask: {name: ask folded, question: Is it folded?, answers: ["yes", "no"], key: folded}
                      - check: {name: folded?, expr: folded == "yes"}
                act: {skill: {name: fold once, skill: scripted, params: {ticks: 3}}}
