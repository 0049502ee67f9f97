tree: bad_task_success
task: {object: towel, success: final_fould}
root:
  check: {expr: "true"}
