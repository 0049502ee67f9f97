# Bench test task (--backend fake): the left arm reaches 0.6 rad, past the measure's 0.5.
tree: bench_reach
description: Reach far enough; the success measure passes.
task: {object: towel, success: final_fold}
root:
  skill: {name: reach, skill: fake_move, params: {arm: left, q: [0.6, 0, 0, 0, 0, 0]}}
