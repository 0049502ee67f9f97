# YAML reads an unquoted true / 3 as a boolean / number, not as the expression text
tree: unquoted_expr
root:
  selector:
    memory: false
    children:
      - check: {expr: true}
      - check: {expr: 3}
