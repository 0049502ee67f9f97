# Acceleration and jerk limits for trajectory planning, per joint 1..6 of each arm.
# Position limits and maximum speeds come from the model (robots/models/gofa_dual/cell.xml).
# The GoFa datasheet gives no acceleration/jerk figures; these are conservative values for a
# collaborative arm (about 0.6 s to full speed on the base axes).
acceleration: [4.0, 4.0, 5.0, 8.0, 8.0, 8.0]   # [rad/s^2]
jerk: [30.0, 30.0, 40.0, 60.0, 60.0, 60.0]       # [rad/s^3]
# Scale applied to the model's maximum speeds for normal motion (1.0 = datasheet speed).
velocity_scale: 0.5
# Cartesian limits for linear (approach / retreat) moves of the TCP.
cartesian:
  velocity: 0.25       # [m/s]
  acceleration: 1.0    # [m/s^2]
  jerk: 10.0           # [m/s^3]
