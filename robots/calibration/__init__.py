"""Hand-eye calibration: ``hand_eye.yaml`` (camera in world) and the routine that writes it.

The routine lives in ``tracer_bt.robots.calibration.calibrate`` (imported on demand: it needs cv2
and
MuJoCo); run it with ``python -m tracer_bt.robots.calibration``.
"""

__all__: list[str] = []
