tree: error_in_subtree
root:
  subtree: {tree: parts/broken_part.yaml}
