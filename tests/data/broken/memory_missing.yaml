tree: memory_missing
root:
  sequence:
    children:
      - check: {expr: "true"}
