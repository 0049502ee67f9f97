tree: call_in_expression
root:
  check: {expr: '__import__("os")'}
