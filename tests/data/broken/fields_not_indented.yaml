tree: fields_not_indented
root:
  sequence:
  memory: true
  children: []
