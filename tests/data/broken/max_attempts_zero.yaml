tree: max_attempts_zero
blackboard:
  folded: {type: str, default: null, enum: ["yes", "no"]}
root:
  feedback:
    verify: folded == "yes"
    act: {skill: {skill: t_wave}}
    max_attempts: 0
