# A long motion beside a leaf whose start() blocks the tick for 10 s and one whose halt() raises:
# for the stop-path tests (Ctrl-C must brake at once and end the run, with the summary).
tree: blocking_task
description: Move the left arm while a broken leaf blocks the tick.
task: {object: towel, success: final_fold}
root:
  parallel:
    name: both
    policy: success_on_all
    children:
      - skill: {name: long move, skill: fake_move, params: {arm: left, q: [3.0, 0, 0, 0, 0, 0]}}
      - sequence:
          name: later
          memory: true
          children:
            - skill: {name: wait, skill: scripted, params: {ticks: 10}}
            - skill: {name: blocks, skill: fake_misbehave, params: {block_start_s: 10.0}}
      - skill: {name: stubborn, skill: fake_misbehave, params: {raise_on_halt: true}}
