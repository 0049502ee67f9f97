# Bench test task (--backend fake): the tree succeeds at 0.3 rad, short of the measure's 0.5.
tree: bench_short
description: Reach short; the tree succeeds but the success measure fails.
task: {object: towel, success: final_fold}
root:
  skill: {name: reach, skill: fake_move, params: {arm: left, q: [0.3, 0, 0, 0, 0, 0]}}
