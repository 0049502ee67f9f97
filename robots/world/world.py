"""The World: one object in a simulated cell, with its ground truth, grasping and measures.

Built by ``tracer_bt.robots.world.make_world`` (robots/world/scene.py). It is a step hook of
the MuJoCo robot (``tracer_bt.robots.mujoco.hooks.StepHook``): after ``spec.compile()`` the
robot calls ``bind(model, data)`` once, ``on_gripper(arm, closed)`` at gripper commands and
``after_step()`` after every ``mj_step``. The World implements ``tracer_bt.protocols.World``.
"""

from __future__ import annotations

from dataclasses import asdict
from typing import TYPE_CHECKING, Any

import numpy as np
from tracer_bt.robots.mujoco.hooks import StepHook
from tracer_bt.robots.world import gt
from tracer_bt.robots.world.build import ARMS, PREFIX, BuiltObject, table_xy
from tracer_bt.robots.world.grasp import Grasper, GraspEvent
from tracer_bt.robots.world.measures import MEASURES, MeasureInput, compute
from tracer_bt.robots.world.randomise import Deformation, Placement, deform
from tracer_bt.robots.world.regions import AFFORDANCES, affordance_regions

from tracer_bt.protocols import CameraFrame, Measure

if TYPE_CHECKING:
    import mujoco
    from tracer_bt.robots.world.options import WorldOptions

__all__ = ["World"]


class World(StepHook):
    """Ground truth, grasping and measures of one object in a compiled, bound cell."""

    def __init__(
        self,
        built: BuiltObject,
        *,
        seed: int,
        texture: str,
        placement: Placement,
        deformation: Deformation,
        options: WorldOptions,
        rng: np.random.Generator,
    ):
        self.built = built
        self.object_name: str = built.odef.name
        self.seed, self.texture = seed, texture
        self.placement, self.deformation, self.options = placement, deformation, options
        self._rng = rng
        self.model: mujoco.MjModel | None = None
        self.data: mujoco.MjData | None = None
        self.grasper: Grasper | None = None
        self._frame_cache: tuple | None = None  # (id, triangle ids, pixel uv, frame)

    # -- hooks ------------------------------------------------------------------------------
    def bind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Resolve ids in the compiled model and put the cloth in its initial deformed state."""
        import mujoco

        self.model, self.data = model, data
        flex = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, self.built.flex_name)
        if flex < 0:
            raise ValueError(
                f"model has no flex {self.built.flex_name!r}: compile the spec that "
                "make_world edited"
            )
        adr, n = model.flex_vertadr[flex], model.flex_vertnum[flex]
        self._bodies = model.flex_vertbodyid[adr : adr + n].copy()
        jnt = model.body_jntadr[self._bodies]
        self._qadr = np.stack([model.jnt_qposadr[jnt + k] for k in range(3)], axis=1)
        self._rest = model.body_pos[self._bodies].copy()  # world: vertex bodies hang off world
        self._rings = np.array(
            [
                model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)]
                for j in self.built.ring_joints
            ],
            dtype=int,
        )
        box = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, PREFIX + "tissue_box")
        self._box_centre = tuple(model.body_pos[box][:2]) if box >= 0 else (0.0, 0.0)
        self.grasper = Grasper(
            model, data, self.built, self._bodies, self.positions, self.options.grasp, self._rng
        )
        self._apply_deformation()
        mujoco.mj_forward(model, data)

    def _apply_deformation(self) -> None:
        if self.deformation.fold is None and self.deformation.wrinkle is None:
            return
        flat3 = deform(
            self.built.flat_uv, self.deformation, self.placement.scale, self.built.heights
        )
        target = np.column_stack(
            [table_xy(flat3[:, :2], self.placement), self._rest[:, 2] + flat3[:, 2]]
        )
        self.data.qpos[self._qadr] = target - self._rest

    def on_gripper(self, arm: str, closed: bool) -> GraspEvent | None:
        """A gripper closed (attach the nearest vertices) or opened (release)."""
        self._require()
        if arm not in ARMS:
            raise ValueError(f"unknown arm {arm!r}; arms: {', '.join(ARMS)}")
        return self.grasper.close(arm) if closed else self.grasper.open(arm)

    def holding(self, arm: str) -> bool:
        """Whether the arm holds cloth now (MujocoRobot reports it in ``ArmState.holding``)."""
        return self.grasper is not None and bool(self.grasper.holding(arm))

    def after_step(self) -> None:
        """Slip checks after each ``mj_step``."""
        if self.grasper is not None:
            self.grasper.after_step()

    # -- state ------------------------------------------------------------------------------
    def _require(self) -> None:
        if self.model is None:
            raise RuntimeError(
                "World is not bound: compile the spec and call bind(model, data) "
                "(MujocoRobot does this)"
            )

    def positions(self) -> np.ndarray:
        """Current vertex positions (n, 3) in world [m] (from qpos: never stale after mj_step)."""
        self._require()
        return self._rest + self.data.qpos[self._qadr]

    def region_points(self, region: str) -> np.ndarray:
        """World positions (k, 3) [m] of a semantic region's vertices now."""
        if region not in self.built.regions:
            from tracer_bt.errors import did_you_mean

            raise KeyError(
                f"{self.object_name} has no region {region!r} "
                f"{did_you_mean(region, self.built.regions)} "
                f"regions: {', '.join(sorted(self.built.regions))}"
            )
        return self.positions()[self.built.regions[region]]

    def regions(self) -> tuple[str, ...]:
        """Names of this object's semantic regions."""
        return tuple(sorted(self.built.regions))

    def settle(self, robot_or_data: Any = None, seconds: float = 1.0) -> None:
        """Let the object come to rest for ``seconds`` of simulated time.

        Args:
            robot_or_data: a Robot with ``spin`` (stepped through it, so its hooks run), or
                None / the bound MjData (stepped here, calling ``after_step``).
            seconds: simulated time [s].
        """
        import mujoco

        self._require()
        if robot_or_data is not None and hasattr(robot_or_data, "spin"):
            robot_or_data.spin(seconds)
            return
        for _ in range(int(round(seconds / self.model.opt.timestep))):
            mujoco.mj_step(self.model, self.data)
            self.after_step()

    # -- ground truth -----------------------------------------------------------------------
    def _visible(self, frame: CameraFrame) -> tuple[np.ndarray, np.ndarray]:
        """(front-most visible triangle per pixel (H, W), vertex pixels (n, 2)) of ``frame``.

        Computed once per frame from the cloth as it is at the first call (take the GT right
        after the frame, before stepping), and kept for the frame's other affordances.
        """
        if self._frame_cache is None or self._frame_cache[0] != id(frame):
            pos = self.positions()
            ids = gt.visible_triangles(pos, self.built.mesh.triangles, frame)
            uv, _ = gt.project(pos, frame)
            self._frame_cache = (id(frame), ids, uv, frame)  # the frame kept: its id stays unique
        return self._frame_cache[1], self._frame_cache[2]

    def object_mask(self, frame: CameraFrame) -> np.ndarray:
        """Object mask (H, W) bool of the frame: visible cloth pixels."""
        return self._visible(frame)[0] >= 0

    def affordance_map(self, frame: CameraFrame, affordance: str) -> np.ndarray:
        """GT soft heatmap (H, W) float32 in [0, 1]; zeros where the affordance does not apply."""
        names = affordance_regions(self.built.odef, affordance)
        ids, uv = self._visible(frame)
        mask = ids >= 0
        member = np.zeros(len(self.built.flat_uv), np.float32)
        for name in names:
            member[self.built.regions[name]] = 1.0
        if not member.any():
            return np.zeros(mask.shape, np.float32)
        region = mask & (gt.interpolate(ids, uv, self.built.mesh.triangles, member) >= 0.5)
        tau = self.options.heatmap_tau_px * frame.depth.shape[1] / 640.0
        return gt.soft_mask(region, mask, max(tau, 0.5))

    def measure(self, name: str) -> Measure:
        """Measure ``name`` now (see ``tracer_bt.robots.world.measures`` for each threshold)."""
        self._require()
        if name not in MEASURES:
            from tracer_bt.errors import did_you_mean

            raise KeyError(
                f"unknown measure {name!r} {did_you_mean(name, MEASURES)} "
                f"measures: {', '.join(MEASURES)}"
            )
        rings = self.data.qpos[self._rings] if len(self._rings) else None
        state = MeasureInput(
            self.positions(), self.built, self.placement.scale, self._box_centre, rings
        )
        try:
            return compute(name, state)
        except KeyError as e:  # a region the measure needs, e.g. a towel has no hood
            raise KeyError(
                f"measure {name!r} does not apply to {self.object_name} (it has no region "
                f"{e.args[0]!r}); its measures: {', '.join(self.measures())}"
            ) from None

    def measures(self) -> tuple[str, ...]:
        """The measures that apply to this object (its success measure last)."""
        return self.built.odef.measures

    def fact(self, topic: str) -> str | None:
        """Ground truth for the oracle VLM: category/hood/sleeve/leg, or a measure -> yes/no.

        None when the topic is unknown or its measure does not apply (a towel's hood).
        """
        if topic in self.built.odef.facts:
            return self.built.odef.facts[topic]
        if topic in MEASURES and self.model is not None:
            try:
                return "yes" if self.measure(topic).passed else "no"
            except KeyError:  # the measure does not apply to this object
                return None
        return None

    def describe(self) -> dict:
        """Everything needed to rebuild this scene (printed so a run can be repeated)."""
        return {
            "object": self.object_name,
            "seed": self.seed,
            "texture": self.texture,
            "scale": round(self.placement.scale, 4),
            "centre": [round(c, 4) for c in self.placement.centre],
            "yaw_deg": round(float(np.degrees(self.placement.yaw)), 2),
            "deformation": asdict(self.deformation),
            "vertices": len(self.built.flat_uv),
            "affordances": [a for a in AFFORDANCES if self.built.odef.affordances.get(a)],
        }
