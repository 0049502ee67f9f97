# The universal TA-CoT tree (TRACER, Sec. "Tree-structured Affordance Chain-of-Thought").
#
# One tree for all 15 AGDDO15 objects. The type layer asks the category: a single-step object
# gets its one affordance primitive; a multi-step object goes down the structure, attribute and
# finalization layers. Every target state is checked by asking the VLM (a `feedback` node), so an
# already-met target skips its action. Named tasks (fold_hoodie.yaml, ...) include this tree and
# add the `task:` metadata.
tree: tacot
description: >-
  Universal TA-CoT tree: type -> structure -> attribute -> finalization, gated on VLM answers,
  acting through affordance-grounded pick-and-place skills.
params:
  arms: {type: str, default: both, enum: [left, right, both]}
  # [m] the garment's thickness lying flat, for flatten's raised-cloth check: one cloth layer;
  # two-layer garments (--set world.layers=2) read flat with it at their 1 mm layers; 0.012 only
  # with --set world.layer_radius=0.003 (docs/world.md)
  cloth_layer: {type: float, default: 0.006}
blackboard:
  category:
    type: str
    default: null
    enum: [bag, cloth_hat, cloth_sleeveless, curtains, dress, hat, long_T-shirt, mask, pants,
           short_T-shirt, shorts, socks, tie, tissue, towel]
    description: the AGDDO15 object in view (type layer)
  hood: {type: str, default: null, enum: ["yes", "no"], description: a hood is present}
  hood_folded: {type: str, default: null, enum: ["yes", "no"]}
  sleeve: {type: str, default: null, enum: [sleeveless, short, long, none]}
  sleeves_at_center: {type: str, default: null, enum: ["yes", "no"]}
  cuffs_at_hem: {type: str, default: null, enum: ["yes", "no"]}
  leg: {type: str, default: null, enum: [short, long, none]}
  legs_folded: {type: str, default: null, enum: ["yes", "no"]}
  rolled: {type: str, default: null, enum: ["yes", "no"]}
  final_fold: {type: str, default: null, enum: ["yes", "no"]}
  tissue_pulled: {type: str, default: null, enum: ["yes", "no"]}
  lifted: {type: str, default: null, enum: ["yes", "no"]}
  curtains_pulled: {type: str, default: null, enum: ["yes", "no"]}
root:
  sequence:
    name: TA-CoT
    memory: true
    children:
      - layer:
          kind: type
          name: type layer
          children:
            - ask:
                name: ask category
                question: Which object is this?
                answers: [bag, cloth_hat, cloth_sleeveless, curtains, dress, hat, long_T-shirt,
                          mask, pants, short_T-shirt, shorts, socks, tie, tissue, towel]
                key: category
            - selector:
                name: route by type
                memory: true
                children:
                  - gate:
                      name: single-step object
                      condition: category in single_step
                      branch:
                        selector:
                          name: single-step primitive
                          memory: true
                          children:
                            - gate:
                                name: tissue
                                condition: category == "tissue"
                                branch:
                                  feedback:
                                    name: pull out tissue
                                    max_attempts: 2
                                    verify:
                                      sequence:
                                        name: tissue pulled?
                                        memory: true
                                        children:
                                          - ask: {question: "Is the tissue pulled out?", answers: ["yes", "no"], key: tissue_pulled}
                                          - check: {expr: tissue_pulled == "yes"}
                                    act:
                                      skill: {name: pull out the tip, skill: pull_out, params: {affordance: pull_out}}
                            - gate:
                                name: curtains
                                condition: category == "curtains"
                                branch:
                                  feedback:
                                    name: pull curtain
                                    max_attempts: 2
                                    verify:
                                      sequence:
                                        name: curtain pulled?
                                        memory: true
                                        children:
                                          - ask: {question: "Is the curtain pulled across?", answers: ["yes", "no"], key: curtains_pulled}
                                          - check: {expr: curtains_pulled == "yes"}
                                    act:
                                      skill: {name: pull the edge, skill: pull, params: {affordance: pull}}
                            - gate:
                                name: hangable (mask, hat, bag, socks)
                                condition: category in ["mask", "hat", "bag", "socks"]
                                branch:
                                  feedback:
                                    name: hang it
                                    max_attempts: 2
                                    verify:
                                      sequence:
                                        name: lifted?
                                        memory: true
                                        children:
                                          - ask: {question: "Is it lifted off the table, hanging?", answers: ["yes", "no"], key: lifted}
                                          - check: {expr: lifted == "yes"}
                                    act:
                                      # 0.32 m: the longest hung by one end (mask 0.27 m by an ear strap) clears the table
                                      skill: {name: lift by the hang region, skill: hang, params: {affordance: hang, dz: 0.32}}
                            - gate:
                                name: tie
                                condition: category == "tie"
                                branch:
                                  feedback:
                                    name: roll it
                                    max_attempts: 2
                                    verify:
                                      sequence:
                                        name: rolled?
                                        memory: true
                                        children:
                                          - ask: {question: "Is the tie rolled up?", answers: ["yes", "no"], key: rolled}
                                          - check: {expr: rolled == "yes"}
                                    act:
                                      skill: {name: roll -> clip, skill: pick_place, params: {pick: roll, place: clip, arm: auto}}
                  - gate:
                      name: multi-step object
                      condition: category in multi_step
                      branch:
                        sequence:
                          name: fold
                          memory: true
                          children:
                            - layer:
                                kind: structure
                                name: structure layer
                                composite: selector
                                children:
                                  - gate:
                                      name: no accessory (pants, shorts, towel)
                                      condition: category in ["pants", "shorts", "towel"]
                                      branch:
                                        # a folded-over corner or hem laid back from depth until at most 3 % of the
                                        # cloth is raised (no flap: one look, no move); the towel's half fold is the
                                        # finalization layer's
                                        skill: {name: flatten, skill: flatten, params: {layer: $cloth_layer}}
                                  - gate:
                                      name: hood
                                      condition:
                                        sequence:
                                          name: hood present?
                                          memory: true
                                          children:
                                            - ask: {question: "Does the garment have a hood?", answers: ["yes", "no"], key: hood}
                                            - check: {expr: hood == "yes"}
                                      branch:
                                        sequence:
                                          name: flatten, then the hood
                                          memory: true
                                          children:
                                            # a cuff folded back along its sleeve (or a corner) laid back from depth first: the
                                            # cuffs' fold cannot lay a cuff that lies on its own sleeve; a flap that will not lie
                                            # back is folded as it lies (the check after the skill)
                                            - selector:
                                                name: flatten first
                                                memory: true
                                                children:
                                                  - skill: {name: flatten, skill: flatten, params: {layer: $cloth_layer}}
                                                  - check: {name: fold as it lies, expr: hood == "yes"}
                                            - feedback:
                                                name: fold the hood back
                                                verify:
                                                  sequence:
                                                    name: hood folded?
                                                    memory: true
                                                    children:
                                                      - ask: {question: "Is the hood folded onto the body?", answers: ["yes", "no"], key: hood_folded}
                                                      - check: {expr: hood_folded == "yes"}
                                                act:
                                                  # `place`: the hoodie's own place affordance (put_hood, just below the neckline, where
                                                  # the goal folds the hood); put_center overshot (a 0.30 m carry)
                                                  skill: {name: grasp_hat -> place, skill: pick_place, params: {pick: grasp_hat, place: place, arm: auto}}
                                  - sequence:
                                      name: no hood
                                      memory: true
                                      children:
                                        - check: {name: hood absent, expr: hood == "no"}
                                        # long T-shirts and tank tops: a cuff folded back along its sleeve, or a corner
                                        # folded over, laid back from depth before the sleeves' fold (a cuff lying on its
                                        # own sleeve cannot be laid at the hem); a flap that will not lie is folded as it
                                        # lies (long T-shirt seed 18: one move, raised 4.7 % -> 0, then both folds met)
                                        - selector:
                                            name: flatten first
                                            memory: true
                                            children:
                                              - gate:
                                                  name: long sleeves and tank tops
                                                  condition: category in ["long_T-shirt", "cloth_sleeveless"]
                                                  branch:
                                                    skill: {name: flatten, skill: flatten, params: {layer: $cloth_layer}}
                                              - check: {name: fold as it lies, expr: hood == "no"}
                            - layer:
                                kind: attribute
                                name: attribute layer
                                composite: selector
                                children:
                                  - gate:
                                      name: tops and dresses
                                      condition: category in ["cloth_hat", "long_T-shirt", "short_T-shirt", "cloth_sleeveless", "dress"]
                                      branch:
                                        sequence:
                                          name: sleeves
                                          memory: true
                                          children:
                                            - ask: {question: "How long are the sleeves?", answers: [sleeveless, short, long, none], key: sleeve}
                                            - selector:
                                                name: by sleeve
                                                memory: true
                                                children:
                                                  - gate:
                                                      name: sleeveless
                                                      condition: sleeve == "sleeveless"
                                                      branch:
                                                        feedback:
                                                          name: straps to centre
                                                          verify:
                                                            sequence:
                                                              name: straps at centre?
                                                              memory: true
                                                              children:
                                                                - ask: {question: "Are the straps at the centre?", answers: ["yes", "no"], key: sleeves_at_center}
                                                                - check: {expr: sleeves_at_center == "yes"}
                                                          act:
                                                            skill: {name: grasp_strap -> put_center, skill: pick_place, params: {pick: grasp_strap, place: put_center, arm: $arms}}
                                                  - gate:
                                                      name: short sleeves
                                                      condition: sleeve == "short"
                                                      branch:
                                                        feedback:
                                                          name: cuffs to centre
                                                          verify:
                                                            sequence:
                                                              name: cuffs at centre?
                                                              memory: true
                                                              children:
                                                                - ask: {question: "Are the sleeves folded to the centre?", answers: ["yes", "no"], key: sleeves_at_center}
                                                                - check: {expr: sleeves_at_center == "yes"}
                                                          act:
                                                            # 3 cm short of the centre line's edge: the goal lays the cuff half way to
                                                            # the centre line (a fold along the seam); carried onto the line, the cuff
                                                            # drags the body's sides in (6 cm; measured on short T-shirt 1072402925).
                                                            # Laid low (arc top 3 cm): a cuff lifted 8 cm on an 8 cm sleeve pulls the
                                                            # shoulder corner in 5-8 cm, and the final fold's shoulder grasp with it
                                                            # (sleeve region error 0.147 -> 0.118 on seed 3, 0.149 -> 0.099 on seed 4)
                                                            skill: {name: grasp_sleeve -> put_center, skill: pick_place, params: {pick: grasp_sleeve, place: put_center, arm: $arms, overshoot: -0.03, lift_height: 0.03, lay_rise: 0.2}}
                                                  - gate:
                                                      name: long sleeves
                                                      condition: sleeve == "long"
                                                      branch:
                                                        feedback:
                                                          name: cuffs to hem
                                                          verify:
                                                            sequence:
                                                              name: cuffs at hem?
                                                              memory: true
                                                              children:
                                                                - ask: {question: "Are the cuffs at the hem?", answers: ["yes", "no"], key: cuffs_at_hem}
                                                                - check: {expr: cuffs_at_hem == "yes"}
                                                          act:
                                                            skill: {name: grasp_sleeve -> put_hem, skill: pick_place, params: {pick: grasp_sleeve, place: put_hem, arm: $arms}}
                                  - gate:
                                      name: pants and shorts
                                      condition: category in ["pants", "shorts"]
                                      branch:
                                        sequence:
                                          name: legs
                                          memory: true
                                          children:
                                            - ask: {question: "How long are the legs?", answers: [short, long, none], key: leg}
                                            - selector:
                                                name: by leg
                                                memory: true
                                                children:
                                                  - gate:
                                                      name: long legs
                                                      condition: leg == "long"
                                                      branch:
                                                        feedback:
                                                          name: leg fold
                                                          verify:
                                                            sequence:
                                                              name: legs folded?
                                                              memory: true
                                                              children:
                                                                - ask: {question: "Are the legs folded?", answers: ["yes", "no"], key: legs_folded}
                                                                - check: {expr: legs_folded == "yes"}
                                                          act:
                                                            skill: {name: pick -> put_pantslegs, skill: pick_place, params: {pick: pick, place: put_pantslegs, arm: $arms}}
                                                  - check: {name: short legs, expr: leg == "short"}
                                  - check: {name: nothing to adapt (towel), expr: category == "towel"}
                            - layer:
                                kind: finalization
                                name: finalization layer
                                composite: selector
                                children:
                                  - gate:
                                      name: tank tops and dresses
                                      condition: category in ["cloth_sleeveless", "dress"]
                                      branch:
                                        feedback:
                                          name: straps to hem
                                          verify:
                                            sequence:
                                              name: folded?
                                              memory: true
                                              children:
                                                - ask: {question: "Is the garment folded in half?", answers: ["yes", "no"], key: final_fold}
                                                - check: {expr: final_fold == "yes"}
                                          act:
                                            # the straps lie 7-10 cm apart on the centre line: palms turned along the carry
                                            # (yaw 90) and grasped at the straps' outer ends, both arms fit (the wrists touch
                                            # under ~9.5 cm), each straight down to the hem line (one shift across the tilted
                                            # strap line laid the top skewed); one arm after the other folded the top edge
                                            # corner first (tuning seeds 1-3: 1st try 0.117-0.168 -> 0.072-0.080, IoU 0.90).
                                            # A dress's shoulders lie 11-13 cm apart as the straps do: one arm after the
                                            # other, the first carry dragged the cloth away from the second arm's planned
                                            # pick (up to 19 cm), which closed on nothing (dress tuning 1-12: 10/12 ->
                                            # 12/12 here, all at the first try, 0.029-0.050 / IoU 0.91-0.96)
                                            skill: {name: grasp_shoulder -> put_hem, skill: pick_place, params: {pick: grasp_shoulder, place: put_hem, arm: $arms, overshoot: 0.025, yaw_deg: 90, min_arm_gap: 0.06, carry: across, pick_at: outer}}
                                  - gate:
                                      name: long sleeves
                                      condition: category == "long_T-shirt"
                                      branch:
                                        feedback:
                                          name: shoulders to hem
                                          verify:
                                            sequence:
                                              name: folded?
                                              memory: true
                                              children:
                                                - ask: {question: "Is the garment folded in half?", answers: ["yes", "no"], key: final_fold}
                                                - check: {expr: final_fold == "yes"}
                                          act:
                                            # each shoulder straight down to the hem line: one is grasped near the neck (its
                                            # outer part lies under the folded sleeve), and one shift across the tilted line
                                            # between the picks carried both 5 cm sideways (seed 18: 1st try 0.097 / IoU 0.796
                                            # -> 0.085 / 0.821; seed 1: 0.097 / 0.760 -> 0.093 / 0.790). Released 1.25 cm
                                            # beyond the hem: the folded half lies ~3 cm shorter than the goal's, and 2.5 cm
                                            # beyond draws the crease down (seed 1 IoU 0.790), 0 leaves the top short (error
                                            # 0.101); 1.25 cm: seed 1 0.097 / 0.819, seed 2 0.085 / 0.849
                                            skill: {name: grasp_shoulder -> put_hem, skill: pick_place, params: {pick: grasp_shoulder, place: put_hem, arm: $arms, overshoot: 0.0125, carry: across}}
                                  - gate:
                                      name: hoodies
                                      condition: category == "cloth_hat"
                                      branch:
                                        feedback:
                                          name: shoulder to hem
                                          verify:
                                            sequence:
                                              name: folded?
                                              memory: true
                                              children:
                                                - ask: {question: "Is the garment folded in half?", answers: ["yes", "no"], key: final_fold}
                                                - check: {expr: final_fold == "yes"}
                                          act:
                                            sequence:
                                              name: fold, then draw the crease out
                                              memory: true
                                              children:
                                                # overshoot as the tops' (below); then the crease, standing as a loop, taken
                                                # low at its foot 10 cm either side of its middle and drawn 2 cm outwards
                                                # (pull_crease; tuning seeds 1-8, 1st try: IoU +0.010, error +0.0016 on
                                                # average, passes 5/8 -> 7/8; docs/skills.md)
                                                - skill: {name: grasp_shoulder -> put_hem, skill: pick_place, params: {pick: grasp_shoulder, place: put_hem, arm: $arms, overshoot: 0.025}}
                                                - skill: {name: draw the crease out, skill: pull_crease}
                                  - gate:
                                      name: short tops
                                      condition: category == "short_T-shirt"
                                      branch:
                                        feedback:
                                          name: shoulder to hem
                                          verify:
                                            sequence:
                                              name: folded?
                                              memory: true
                                              children:
                                                - ask: {question: "Is the garment folded in half?", answers: ["yes", "no"], key: final_fold}
                                                - check: {expr: final_fold == "yes"}
                                          act:
                                            # overshoot: shoulders laid onto the hem slide back towards the fold line as they
                                            # are let go (a hoodie's landed ~5 cm short); 2.5 cm tuned on hoodie seeds 1 and 3
                                            skill: {name: grasp_shoulder -> put_hem, skill: pick_place, params: {pick: grasp_shoulder, place: put_hem, arm: $arms, overshoot: 0.025}}
                                  - gate:
                                      name: pants and shorts
                                      condition: category in ["pants", "shorts"]
                                      branch:
                                        feedback:
                                          name: waist to legs
                                          verify:
                                            sequence:
                                              name: folded?
                                              memory: true
                                              children:
                                                - ask: {question: "Is it folded in half?", answers: ["yes", "no"], key: final_fold}
                                                - check: {expr: final_fold == "yes"}
                                          act:
                                            # 3 cm short of the leg ends: laid onto them, the waist drags the legs below
                                            # along (error 0.093-0.099, IoU 0.81-0.83 on shorts seeds 1-3; 3 cm short:
                                            # 0.062, 0.95; 3 cm beyond: 0.21); long pants end `met` before this step
                                            skill: {name: grasp_pantswaist -> put_hem, skill: pick_place, params: {pick: grasp_pantswaist, place: put_hem, arm: $arms, overshoot: -0.03}}
                                  - gate:
                                      name: towel
                                      condition: category == "towel"
                                      branch:
                                        feedback:
                                          name: half fold
                                          verify:
                                            sequence:
                                              name: folded?
                                              memory: true
                                              children:
                                                - ask: {question: "Is the towel folded in half?", answers: ["yes", "no"], key: final_fold}
                                                - check: {expr: final_fold == "yes"}
                                          act:
                                            skill: {name: pick -> place, skill: pick_place, params: {pick: pick, place: place, arm: $arms}}
