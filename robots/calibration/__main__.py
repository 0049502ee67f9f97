"""``python -m tracer_bt.robots.calibration``: calibrate the camera in the simulator, write
hand_eye.yaml.
"""

from tracer_bt.robots.calibration.calibrate import main

raise SystemExit(main())
