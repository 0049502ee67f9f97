# Prompts of the universal TA-CoT tree (tacot.yaml) for VLM backends that read text
# (--vlm openai). A query's user text is: the layer's text, what earlier layers concluded
# (`context`, only once something is concluded), the question, `answer_format`, and `retry`
# when the model's previous reply was unusable. Placeholders: {question} {answers}
# {concluded} {layer} {previous_reply}. Edit freely; `--vlm openai` checks this file at start.
system: >-
  You are the visual reasoning core of a dual-arm robot that manipulates cloth on a table.
  You look at the camera image and answer one question at a time about the object on the
  table, exactly as asked, with one of the allowed answers and nothing else.
layers:
  type: >-
    Type layer: decide which object this is. Single-step objects (tissue, curtains, mask,
    hat, bag, socks, tie) get one action; garments and towels are folded layer by layer.
  structure: >-
    Structure layer: look for accessories that break the flat shape, such as a hood, and
    whether they are already folded back onto the body.
  attribute: >-
    Attribute layer: judge the length of the sleeves or legs and whether they already lie
    where the fold needs them (cuffs at the centre or at the hem, legs folded up).
  finalization: >-
    Finalization layer: judge whether the object is folded in half, one half lying on the
    other, edges aligned.
context: "Earlier layers concluded: {concluded}."
questions:
  category: "Which object is on the table? Choose from: {answers}."
  hood: Does the garment have a hood (a flap of cloth above the collar)?
  hood_folded: Is the hood folded down onto the body of the garment, not sticking out above the collar?
  sleeve: How long are the sleeves? sleeveless means straps only; none means the object has no sleeves.
  sleeves_at_center: Are both sleeves (or straps) folded in so that they lie near the centre line of the body?
  cuffs_at_hem: Are both cuffs lying at the bottom hem of the garment?
  leg: How long are the legs? none means the object has no legs.
  legs_folded: Are the legs folded up so that their ends lie at the waist band?
  final_fold: "{question} One half should lie on the other."
  tissue_pulled: Is the tissue pulled all the way out of its box?
  curtains_pulled: Is the curtain pulled across, away from where it hung?
  lifted: Is the object lifted off the table, hanging in the air?
  rolled: Is the tie rolled up?
answer_format: "Answer with exactly one of: {answers}."
retry: >-
  Your previous reply was "{previous_reply}", which is not one of the allowed answers.
  Reply with one of them only: {answers}.
