# Pull a curtain along its rod by the leading edge.
# The universal TA-CoT tree (tacot.yaml) with this task's object and success measure: the
# type layer still asks the category, so the same tree routes any object it is shown.
tree: pull_curtain
description: "Pull a curtain along its rod by the leading edge."
task: {object: curtains, success: curtains_pulled}
root:
  subtree: {tree: tacot, name: TA-CoT (curtains)}
