tree: include_cycle
root:
  subtree: {tree: parts/cycle_b.yaml}
