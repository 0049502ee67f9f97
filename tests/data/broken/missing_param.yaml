tree: missing_param
root:
  skill:
    skill: t_grasp
    params: {speed: 0.2}
