# Fold a T-shirt (long or short sleeves; set --set object=long_T-shirt for long): sleeves, then shoulders to hem.
# The universal TA-CoT tree (tacot.yaml) with this task's object and success measure: the
# type layer still asks the category, so the same tree routes any object it is shown.
tree: fold_tshirt
description: "Fold a T-shirt (long or short sleeves; set --set object=long_T-shirt for long): sleeves, then shoulders to hem."
task: {object: short_T-shirt, success: final_fold}
root:
  subtree: {tree: tacot, name: TA-CoT (short_T-shirt)}
