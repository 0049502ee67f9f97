tree: sleeves_fold
params:
  arm: {type: str, enum: [left, right]}
root:
  skill: {skill: t_wave, params: {arm: $arm}}
