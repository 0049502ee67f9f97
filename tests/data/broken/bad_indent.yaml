tree: bad_indent
root:
  sequence:
    memory: true
    children:
      - check: {expr: "true"}
     - check: {expr: "false"}
