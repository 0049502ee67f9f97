# Pull a tissue out of its box by the tip.
# The universal TA-CoT tree (tacot.yaml) with this task's object and success measure: the
# type layer still asks the category, so the same tree routes any object it is shown.
tree: pull_out_tissue
description: "Pull a tissue out of its box by the tip."
task: {object: tissue, success: tissue_pulled}
root:
  subtree: {tree: tacot, name: TA-CoT (tissue)}
