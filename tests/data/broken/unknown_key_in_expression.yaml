tree: unknown_key_in_expression
blackboard:
  sleeve: {type: str, default: null}
  category: {type: str, default: null}
root:
  gate:
    condition: category in multi_step and slev == "long"
    branch: {check: {expr: "true"}}
