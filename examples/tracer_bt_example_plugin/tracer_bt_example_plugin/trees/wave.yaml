# Uses the plug-in's skill by name, exactly like a built-in one.
tree: wave
description: Wave the left arm twice, then the right arm once.
root:
  sequence:
    name: greet
    memory: true
    children:
      - skill: {name: wave left, skill: wave_arm, params: {arm: left, times: 2}}
      - skill: {name: wave right, skill: wave_arm, params: {arm: right, times: 1, amplitude: 0.2}}
