# Fold a towel in half: far corners onto the near corners.
# The universal TA-CoT tree (tacot.yaml) with this task's object and success measure: the
# type layer still asks the category, so the same tree routes any object it is shown.
tree: fold_towel
description: "Fold a towel in half: far corners onto the near corners."
task: {object: towel, success: final_fold}
root:
  subtree: {tree: tacot, name: TA-CoT (towel)}
