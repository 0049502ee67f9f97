# Fold shorts: flatten, waist to legs.
# The universal TA-CoT tree (tacot.yaml) with this task's object and success measure: the
# type layer still asks the category, so the same tree routes any object it is shown.
tree: fold_shorts
description: "Fold shorts: flatten, waist to legs."
task: {object: shorts, success: final_fold}
root:
  subtree: {tree: tacot, name: TA-CoT (shorts)}
