tree: unknown_skill
root:
  sequence:
    memory: true
    children:
      - skill: {skill: t_wav, params: {arm: left}}
