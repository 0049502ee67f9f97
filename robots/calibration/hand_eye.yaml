camera_in_world:
  frame: OpenCV optical frame (x right, y down, z forward) in world
  position:
  - -0.098402
  - -0.0
  - 1.10078
  quaternion:
  - 0.17437248
  - -0.68526946
  - 0.68526946
  - -0.17437248
calibration:
  method: PnP (SQPnP + LM) of a gripper-borne marker, simulator
  views: 72
  reprojection_rms_px: 0.3264
  reprojection_max_px: 0.6875
  error_vs_ground_truth_mm: 1.778
  error_vs_ground_truth_deg: 0.0599
