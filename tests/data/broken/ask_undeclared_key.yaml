tree: ask_undeclared_key
blackboard:
  category: {type: str, default: null, enum: [towel, tissue]}
root:
  sequence:
    memory: true
    children:
      - ask: {question: "Which object?", answers: [towel, tissue], key: categroy}
      - ask: {question: "Which object?", answers: [towel, socks], key: category}
