tree: unknown_field
root:
  selector:
    memory: true
    childs: []
