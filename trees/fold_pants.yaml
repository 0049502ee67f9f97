# Fold long pants: flatten, fold the legs, waist to legs.
# The universal TA-CoT tree (tacot.yaml) with this task's object and success measure: the
# type layer still asks the category, so the same tree routes any object it is shown.
tree: fold_pants
description: "Fold long pants: flatten, fold the legs, waist to legs."
task: {object: pants, success: final_fold}
root:
  subtree: {tree: tacot, name: TA-CoT (pants)}
