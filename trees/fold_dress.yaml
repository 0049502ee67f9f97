# Fold a dress: straps to the centre, shoulders to hem.
# The universal TA-CoT tree (tacot.yaml) with this task's object and success measure: the
# type layer still asks the category, so the same tree routes any object it is shown.
tree: fold_dress
description: "Fold a dress: straps to the centre, shoulders to hem."
task: {object: dress, success: final_fold}
root:
  subtree: {tree: tacot, name: TA-CoT (dress)}
