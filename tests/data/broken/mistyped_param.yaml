tree: mistyped_param
root:
  sequence:
    memory: true
    children:
      - skill:
          skill: t_wave
          params: {arm: up, times: "two"}
      - skill:
          skill: t_grasp
          params: {affordance: pick, speed: fast, side: middle, point: [0.5]}
