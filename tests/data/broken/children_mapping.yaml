# children written as a mapping instead of a list
tree: children_mapping
root:
  sequence:
    memory: true
    children:
      check: {expr: "true"}
