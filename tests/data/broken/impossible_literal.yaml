tree: impossible_literal
blackboard:
  sleeve: {type: str, default: null, enum: [sleeveless, short, long]}
  count: {type: int, default: 0}
root:
  sequence:
    memory: true
    children:
      - check: {expr: 'sleeve == "lnog"'}
      - check: {expr: 'count == "3" or sleeve in ["short", "medium"]'}
      - check: {expr: 'sleeve != null and "long" == sleeve and count < 3'}
