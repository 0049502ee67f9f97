tree: bad_expression
blackboard:
  sleeve: {type: str, default: null}
root:
  check: {expr: 'sleeve = "long"'}
