# A key declared with a bad type: one error for the declaration, none for its uses.
tree: declared_badly
blackboard:
  sleeve: {type: string, default: long}
  count: int
root:
  check: {expr: 'sleeve == "long" and count > 1'}
