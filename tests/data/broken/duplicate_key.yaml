tree: duplicate_key
root:
  sequence:
    memory: true
    memory: false
    children: []
