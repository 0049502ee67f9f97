tree: many-errors
blackboard:
  count: {type: int, default: zero}
root:
  parallel:
    policy: success_on_any
    children:
      - oneshot: {policy: on_success, child: {inverter: {}}}
      - check: {expr: "count >"}
      - sequence: {memory: yes, children: [{check: {expr: "true"}}]}
