tree: missing_subtree
root:
  subtree: {tree: sleeve_fold}
