tree: task_success_of_another_object
task: {object: mask, success: final_fold}
root:
  check: {expr: "true"}
