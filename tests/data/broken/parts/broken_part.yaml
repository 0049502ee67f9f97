tree: broken_part
root:
  retry:
    attempts: 0
    child: {timeout: {seconds: -1, child: {check: {expr: "true"}}}}
