tree: wrong_answers_type
blackboard:
  hood: {type: str, default: null}
  sleeve: {type: str, default: null}
root:
  sequence:
    memory: true
    children:
      - ask: {question: "Is there a hood?", answers: [yes, no], key: hood}
      - ask: {question: "How long are the sleeves?", answers: long, key: sleeve}
