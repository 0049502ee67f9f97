# Test tree: fold the sleeves, then run the attribute layer's feedback on them. The feedback's
# verify finds the target already met, so its act (a second fold) must never run.
tree: sleeve_already_folded
description: "Sleeves folded first; the feedback must skip its redundant act."
task: {object: long_T-shirt, success: cuffs_at_hem}
blackboard:
  cuffs_at_hem: {type: str, default: null, enum: ["yes", "no"]}
root:
  sequence:
    name: fold, then verify
    memory: true
    children:
      - skill: {name: fold the sleeves first, skill: pick_place, params: {pick: grasp_sleeve, place: put_hem, arm: both}}
      - feedback:
          name: cuffs to hem
          verify:
            sequence:
              name: cuffs at hem?
              memory: true
              children:
                - ask: {question: "Are the cuffs at the hem?", answers: ["yes", "no"], key: cuffs_at_hem}
                - check: {expr: cuffs_at_hem == "yes"}
          act:
            skill: {name: redundant fold, skill: pick_place, params: {pick: grasp_sleeve, place: put_hem, arm: both}}
