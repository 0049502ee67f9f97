# One long motion: 3 rad at 1 rad/s (3 s of tree time), for halting tests.
tree: slow_task
description: Move the left arm far, slowly.
task: {object: towel, success: final_fold}
root:
  sequence:
    name: root
    memory: true
    children:
      - skill: {name: long move, skill: fake_move, params: {arm: left, q: [3.0, 0, 0, 0, 0, 0]}}
      - skill: {name: after, skill: scripted, params: {ticks: 1}}
