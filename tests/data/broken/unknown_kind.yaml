tree: unknown_kind
root:
  sequense:
    memory: true
    children: []
