camera_in_world:
  frame: OpenCV optical frame (x right, y down, z forward) in world
  position:
  - -0.1
  - 0.0
  - 1.1
  quaternion:
  - 0.17473089
  - -0.68517816
  - 0.68517816
  - -0.17473089
calibration:
  note: ground truth from the model; run python -m robots.calibration to estimate
    it
