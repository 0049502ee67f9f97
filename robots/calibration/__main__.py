"""``python -m tracer_bt.robots.calibration``: calibrate the camera in the simulator, write
hand_eye.yaml.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from tracer_bt.robots.calibration.calibrate import main  # noqa: E402

raise SystemExit(main())
