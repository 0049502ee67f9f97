# Bench test task for the simulator: the towel is laid out and left as it is (never folded).
tree: bench_idle
description: Do nothing for a tick; the fold measure fails on the flat towel.
task: {object: towel, success: final_fold}
root:
  skill: {name: idle, skill: scripted, params: {ticks: 1}}
