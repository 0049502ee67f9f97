# Lift a face mask by its ear straps and hold it hanging.
# The universal TA-CoT tree (tacot.yaml) with this task's object and success measure: the
# type layer still asks the category, so the same tree routes any object it is shown.
tree: hang_mask
description: "Lift a face mask by its ear straps and hold it hanging."
task: {object: mask, success: lifted}
root:
  subtree: {tree: tacot, name: TA-CoT (mask)}
