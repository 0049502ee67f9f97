tree: duplicate_names
root:
  selector:
    memory: false
    children:
      - check: {name: ready, expr: "true"}
      - check: {name: ready, expr: "false"}
