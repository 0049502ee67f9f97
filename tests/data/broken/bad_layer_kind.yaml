tree: bad_layer_kind
root:
  layer:
    kind: structur
    children: []
