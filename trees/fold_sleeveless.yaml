# Fold a sleeveless top: straps to the centre, shoulders to hem.
# The universal TA-CoT tree (tacot.yaml) with this task's object and success measure: the
# type layer still asks the category, so the same tree routes any object it is shown.
tree: fold_sleeveless
description: "Fold a sleeveless top: straps to the centre, shoulders to hem."
task: {object: cloth_sleeveless, success: final_fold}
root:
  subtree: {tree: tacot, name: TA-CoT (cloth_sleeveless)}
