tree: extra_param
root:
  skill:
    skill: t_wave
    params:
      arm: left
      tims: 3
