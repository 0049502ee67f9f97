tree: tab
root:
  sequence:
	memory: true
    children: []
