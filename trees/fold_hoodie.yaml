# Fold a hoodie: hood onto the body, cuffs to the hem, shoulders to the hem.
# The universal TA-CoT tree (tacot.yaml) with this task's object and success measure: the
# type layer still asks the category, so the same tree routes any object it is shown.
tree: fold_hoodie
description: "Fold a hoodie: hood onto the body, cuffs to the hem, shoulders to the hem."
task: {object: cloth_hat, success: final_fold}
params:
  cloth_layer: {type: float, default: 0.006}  # 0.012 only for 3 mm two-layer garments (tacot.yaml)
root:
  subtree: {tree: tacot, name: TA-CoT (cloth_hat), params: {cloth_layer: $cloth_layer}}
