tree: subtree_params
root:
  sequence:
    memory: true
    children:
      - subtree: {tree: sleeves_fold, params: {arms: left}}
      - subtree: {tree: sleeves_fold, params: {arm: up}}
