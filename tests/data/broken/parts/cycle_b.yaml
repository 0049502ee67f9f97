tree: cycle_b
root:
  sequence:
    memory: true
    children:
      - subtree: {tree: ../include_cycle.yaml}
