tree: bad_task_object
task: {object: hoody, success: final_fold}
root:
  check: {expr: "true"}
