# Acceleration and jerk limits for trajectory planning, per joint 1..6 of each arm.
# Position limits and maximum speeds come from the model (robots/models/gofa_dual/cell.xml).
# The GoFa datasheet gives no acceleration/jerk figures; these are conservative values for a
# collaborative arm (about 0.6 s to full speed on the base axes).
acceleration: [4.0, 4.0, 5.0, 8.0, 8.0, 8.0]   # [rad/s^2]
jerk: [30.0, 30.0, 40.0, 60.0, 60.0, 60.0]       # [rad/s^3]
# Scale applied to the model's maximum speeds for normal motion (1.0 = datasheet speed).
velocity_scale: 0.5
# Cartesian limits for linear moves of the TCP (descend, lift, carry, lower, retreat).
cartesian:
  velocity: 0.25       # [m/s]
  acceleration: 1.0    # [m/s^2]
  jerk: 10.0           # [m/s^3]
# Free-space moves: arms whose grippers are open carry nothing (approach, the descent to a
# grasp, the retreat after a release, home), so they move at 0.9 of the datasheet speeds
# (below the hard limit, which a brake may use) with the accelerations above doubled and the
# jerks x 2.83 (the same profile time-scaled by 1.41: 0.3 s to full speed on the base axes);
# lines at twice the TCP speed, accelerations doubled.
# An arm whose gripper is closed (holding or laying cloth) keeps the limits above.
free_space:
  velocity_scale: 0.9
  acceleration: [8.0, 8.0, 10.0, 16.0, 16.0, 16.0]   # [rad/s^2]
  jerk: [85.0, 85.0, 113.0, 170.0, 170.0, 170.0]     # [rad/s^3]
  cartesian:
    velocity: 0.5      # [m/s]
    acceleration: 2.0  # [m/s^2]
    jerk: 28.0         # [m/s^3]
