# ruff: noqa: E501  (the MJCF template keeps one XML element per line)
"""Write ``cell.xml`` from one arm template, so that both arms are the same by construction.

Run ``python -m tracer_bt.robots.models.gofa_dual.generate`` after editing; a test checks that the
committed ``cell.xml`` equals what this prints. The numbers are explained in README.md.
"""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["render_cell"]

# GoFa CRB 15000-5/0.95 joint speeds [rad/s] (125, 125, 140, 200, 200, 200 deg/s).
_MAX_SPEED = (2.1817, 2.1817, 2.4435, 3.4907, 3.4907, 3.4907)

_ARM = """
    <body name="{p}_base" pos="0 {y} 0">
      <geom name="{p}_pedestal" type="box" pos="0 0 -0.375" size="0.1 0.1 0.375" rgba="0.3 0.3 0.32 1" contype="0" conaffinity="0"/>
      <geom name="{p}_base_geom" type="cylinder" fromto="0 0 0 0 0 0.2" size="0.085" rgba="0.9 0.9 0.9 1" contype="0" conaffinity="0"/>
      <body name="{p}_link_1" pos="0 0 0.265" gravcomp="1">
        <inertial pos="0 0 -0.03" mass="4.5" diaginertia="0.03 0.03 0.02"/>
        <joint name="{p}_joint_1" axis="0 0 1" range="-3.14159 3.14159" armature="0.1" damping="1"/>
        <geom name="{p}_link_1_geom" type="cylinder" fromto="0 -0.075 0 0 0.075 0" size="0.075" rgba="0.9 0.9 0.9 1" contype="0" conaffinity="0"/>
        <body name="{p}_link_2" pos="0 0 0" gravcomp="1">
          <inertial pos="0 0 0.22" mass="6" diaginertia="0.12 0.12 0.01"/>
          <joint name="{p}_joint_2" axis="0 1 0" range="-3.14159 3.14159" armature="0.1" damping="1"/>
          <geom name="{p}_link_2_geom" type="capsule" fromto="0 0 0 0 0 0.444" size="0.06" rgba="0.9 0.9 0.9 1" contype="0" conaffinity="0"/>
          <body name="{p}_link_3" pos="0 0 0.444" gravcomp="1">
            <inertial pos="0 0 0.05" mass="3" diaginertia="0.01 0.01 0.01"/>
            <joint name="{p}_joint_3" axis="0 1 0" range="-3.92699 1.48353" armature="0.1" damping="1"/>
            <geom name="{p}_link_3_geom" type="capsule" fromto="0 -0.02 0 0 -0.02 0.11" size="0.055" rgba="0.9 0.9 0.9 1" contype="0" conaffinity="0"/>
            <body name="{p}_link_4" pos="0 0 0.11" gravcomp="1">
              <inertial pos="0.24 0 0" mass="3" diaginertia="0.005 0.06 0.06"/>
              <joint name="{p}_joint_4" axis="1 0 0" range="-3.14159 3.14159" armature="0.05" damping="0.5"/>
              <geom name="{p}_link_4_geom" type="capsule" fromto="0.04 0 0 0.43 0 0" size="0.05" rgba="0.9 0.9 0.9 1" contype="0" conaffinity="0"/>
              <body name="{p}_link_5" pos="0.47 0 0" gravcomp="1">
                <inertial pos="0.05 0 0.04" mass="1.5" diaginertia="0.003 0.003 0.003"/>
                <joint name="{p}_joint_5" axis="0 1 0" range="-3.14159 3.14159" armature="0.05" damping="0.5"/>
                <geom name="{p}_link_5_geom" type="capsule" fromto="0 0 0 0 0 0.08" size="0.045" rgba="0.2 0.2 0.22 1" contype="0" conaffinity="0"/>
                <geom name="{p}_link_5_wrist" type="capsule" fromto="0 0 0.08 0.07 0 0.08" size="0.04" rgba="0.9 0.9 0.9 1" contype="0" conaffinity="0"/>
                <body name="{p}_link_6" pos="0.101 0 0.08" gravcomp="1">
                  <inertial pos="0.01 0 0" mass="0.3" diaginertia="0.0005 0.0005 0.0005"/>
                  <joint name="{p}_joint_6" axis="1 0 0" range="-3.14159 3.14159" armature="0.05" damping="0.5"/>
                  <geom name="{p}_flange" type="cylinder" fromto="0 0 0 0.02 0 0" size="0.04" rgba="0.2 0.2 0.22 1" contype="0" conaffinity="0"/>
                  <site name="{p}_tool0" pos="0 0 0" quat="0.70711 0 0.70711 0" size="0.005"/>
                  <!-- Hand frame = TCP: tool0 turned 180 deg about its z, 0.14 m out along it. -->
                  <body name="{p}_gripper" pos="0.14 0 0" quat="0 0.70711 0 0.70711" gravcomp="1">
                    <inertial pos="0 0 -0.1" mass="0.8" diaginertia="0.002 0.002 0.001"/>
                    <site name="{p}_tcp" pos="0 0 0" size="0.006" rgba="1 0.2 0.2 0.6"/>
                    <geom name="{p}_coupling" type="cylinder" fromto="0 0 -0.14 0 0 -0.12" size="0.035" rgba="0.2 0.2 0.22 1" contype="0" conaffinity="0"/>
                    <geom name="{p}_palm" type="box" pos="0 0 -0.105" size="0.025 0.065 0.015" rgba="0.25 0.25 0.3 1" contype="2" conaffinity="2"/>
                    <body name="{p}_finger_a" pos="0 0 0">
                      <inertial pos="0 0.006 -0.045" mass="0.05" diaginertia="2e-5 2e-5 1e-5"/>
                      <joint name="{p}_finger_a" type="slide" axis="0 1 0" range="0 0.04" damping="4"/>
                      <geom name="{p}_finger_a_geom" type="box" pos="0 0.006 -0.045" size="0.01 0.006 0.045" rgba="0.15 0.15 0.15 1" contype="2" conaffinity="2" friction="1.5 0.05 0.001"/>
                    </body>
                    <body name="{p}_finger_b" pos="0 0 0">
                      <inertial pos="0 -0.006 -0.045" mass="0.05" diaginertia="2e-5 2e-5 1e-5"/>
                      <joint name="{p}_finger_b" type="slide" axis="0 -1 0" range="0 0.04" damping="4"/>
                      <geom name="{p}_finger_b_geom" type="box" pos="0 -0.006 -0.045" size="0.01 0.006 0.045" rgba="0.15 0.15 0.15 1" contype="2" conaffinity="2" friction="1.5 0.05 0.001"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>"""

_CELL = """<!-- GENERATED by robots/models/gofa_dual/generate.py: edit that file, not this one. -->
<mujoco model="gofa_dual_cell">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.004" gravity="0 0 -9.81">
    <flag sleep="enable"/>
  </option>
  <visual>
    <quality shadowsize="0" offsamples="0"/>
    <global offwidth="640" offheight="480"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.55 0.55 0.58" rgb2="0.45 0.45 0.48" width="256" height="256"/>
    <material name="floor_mat" texture="floor_tex" texrepeat="8 8"/>
    <material name="table_mat" rgba="0.62 0.5 0.38 1"/>
  </asset>
  <custom>
{numerics}
  </custom>
  <worldbody>
    <light name="top_light" pos="0.5 0 2.5" dir="0 0 -1" directional="true" castshadow="false" diffuse="0.6 0.6 0.6"/>
    <geom name="floor" type="plane" pos="0 0 -0.75" size="3 3 0.05" material="floor_mat" contype="1" conaffinity="1"/>
    <!-- The arms come first, under one body: Pinocchio's MJCF parser reads only the first
         top-level body of the worldbody. -->
    <body name="robot">{arms}
    </body>
    <body name="table">
      <geom name="table_top" type="box" pos="0.55 0 -0.02" size="0.45 0.6 0.02" material="table_mat" contype="1" conaffinity="1" friction="0.8 0.005 0.0001"/>
      <geom name="table_leg_1" type="box" pos="0.15 0.55 -0.395" size="0.03 0.03 0.355" material="table_mat" contype="0" conaffinity="0"/>
      <geom name="table_leg_2" type="box" pos="0.15 -0.55 -0.395" size="0.03 0.03 0.355" material="table_mat" contype="0" conaffinity="0"/>
      <geom name="table_leg_3" type="box" pos="0.95 0.55 -0.395" size="0.03 0.03 0.355" material="table_mat" contype="0" conaffinity="0"/>
      <geom name="table_leg_4" type="box" pos="0.95 -0.55 -0.395" size="0.03 0.03 0.355" material="table_mat" contype="0" conaffinity="0"/>
    </body>
    <!-- D435i-like colour camera: vertical fov 42.5 deg, 640x480, above and behind the table. -->
    <camera name="ego_camera" pos="-0.1 0 1.1" xyaxes="0 -1 0 0.8779 0 0.4789" fovy="42.5" resolution="640 480"/>
  </worldbody>
  <contact>
    <exclude body1="left_finger_a" body2="left_finger_b"/>
    <exclude body1="right_finger_a" body2="right_finger_b"/>
  </contact>
  <equality>
    <joint name="left_finger_coupling" joint1="left_finger_b" joint2="left_finger_a" polycoef="0 1 0 0 0"/>
    <joint name="right_finger_coupling" joint1="right_finger_b" joint2="right_finger_a" polycoef="0 1 0 0 0"/>
  </equality>
  <actuator>
    <!-- ctrl = finger opening [m] (gear 2: two fingers move q each). -->
    <position name="left_gripper" joint="left_finger_a" gear="2" kp="60" ctrlrange="0 0.08" forcerange="-40 40"/>
    <position name="right_gripper" joint="right_finger_a" gear="2" kp="60" ctrlrange="0 0.08" forcerange="-40 40"/>
  </actuator>
  <keyframe>
    <key name="home" qpos="{home}" ctrl="0.08 0.08"/>
  </keyframe>
</mujoco>
"""

# Home (left arm): TCP pointing down at (0.30, 0.50, 0.30), yaw 0, out of the camera's way.
# The right arm mirrors it (joints 1, 4, 6 change sign).
_HOME_LEFT = (0.5155, -0.4749, 0.9536, 0.0, 1.0921, 0.5155)
_MIRROR = (-1, 1, 1, -1, 1, -1)


def render_cell() -> str:
    """The cell MJCF text (both arms from one template)."""
    arms = "\n".join(_ARM.format(p=p, y=y) for p, y in (("left", 0.33), ("right", -0.33)))
    numerics = "\n".join(
        f'    <numeric name="max_speed_{p}_joint_{i + 1}" data="{v}"/>'
        for p in ("left", "right")
        for i, v in enumerate(_MAX_SPEED)
    )
    left = " ".join(f"{v:g}" for v in _HOME_LEFT) + " 0.04 0.04"
    right = " ".join(f"{v * m:g}" for v, m in zip(_HOME_LEFT, _MIRROR)) + " 0.04 0.04"
    home = f"{left} {right}"
    return _CELL.format(arms=arms, numerics=numerics, home=home)


def main() -> int:
    """Write cell.xml next to this file."""
    out = Path(__file__).with_name("cell.xml")
    out.write_text(render_cell())
    sys.stdout.write(f"wrote {out}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
