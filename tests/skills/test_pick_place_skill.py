"""The pick_place skill ticked in a py_trees tree against the fake robot and scripted heatmaps."""

import numpy as np
import py_trees
import pytest
from tracer_bt.skills.overlay import flush_overlays
from tracer_bt.skills.pick_place import PickPlace

from tracer_bt.context import RunContext
from tracer_bt.errors import SkillError
from tracer_bt.failures import Failure, FailureKind

Status = py_trees.common.Status


class ScriptedHeat:
    """Perception double: a fixed heatmap per affordance; counts the calls."""

    def __init__(self, maps):
        self.maps = maps
        self.calls = []

    def predict(self, frame, affordance, object_name=None):
        self.calls.append(affordance)
        return self.maps[affordance]


class Journal:
    def __init__(self):
        self.events = []

    def event(self, name, **data):
        self.events.append((name, data))


def make(robot, params, maps, tmp_path=None):
    ctx = RunContext(robot=robot, perception=ScriptedHeat(maps), journal=Journal())
    if tmp_path is not None:
        ctx.run_dir = tmp_path
    skill = PickPlace("fold sleeves", PickPlace.Params(**params))
    skill.setup(context=ctx)
    return skill, ctx


def tick_until_done(skill, robot, limit=200):
    for n in range(limit):
        skill.tick_once()
        if skill.status != Status.RUNNING:
            return n
        robot.spin(0.05)
    raise AssertionError("skill never finished")


@pytest.fixture
def maps(blobs):
    return {
        "grasp_sleeve": blobs([(40, 60), (120, 60)]),
        "put_hem": blobs([(40, 100), (120, 100)]),
    }


def test_both_arms_run_the_eight_motions_in_order(fake_robot, down_frame, maps, tmp_path):
    robot = fake_robot(frame=down_frame())
    skill, ctx = make(
        robot, {"pick": "grasp_sleeve", "place": "put_hem", "arm": "both"}, maps, tmp_path
    )
    tick_until_done(skill, robot)
    assert skill.status == Status.SUCCESS, skill.reason
    kinds = [(e[0], e[2] if e[0] == "move_poses" else None) for e in robot.log]
    assert kinds == [
        ("move_poses", False),  # approach
        ("move_poses", True),  # descend
        ("set_gripper", None), ("set_gripper", None),  # close both
        ("move_poses", True),  # lift
        ("move_poses", True),  # carry
        ("move_poses", True),  # lower
        ("set_gripper", None), ("set_gripper", None),  # open both
        ("move_poses", True),  # retreat
        ("move_joints", None),  # home
    ]  # fmt: skip
    descend, lift, carry, lower = (robot.log[i][1] for i in (1, 4, 5, 6))
    np.testing.assert_allclose(descend["left"].position, [0.5, 0.4, 0.004])  # floor above table
    # the laying arc from the grasp (0.5, y, 0.004) to the release (0.1, y, 0.02), its top
    # max(lift_height 0.08, lay_rise 0.3 x carry 0.4 m) = 0.12 m above their line: the lift a
    # quarter of the way (1 - cos 60 deg) / 2 at sin 60 of the top, the carry three quarters
    top = 0.12 * np.sin(np.pi / 3)
    np.testing.assert_allclose(lift["right"].position, [0.4, -0.4, 0.004 + 0.25 * 0.016 + top])
    np.testing.assert_allclose(carry["right"].position, [0.2, -0.4, 0.004 + 0.75 * 0.016 + top])
    np.testing.assert_allclose(lower["left"].position, [0.1, 0.4, 0.02])
    names = [e[0] for e in ctx.journal.events]
    assert names.count("pick_place_plan") == 1 and names[-1] == "pick_place_done"
    plan = next(d for e, d in ctx.journal.events if e == "pick_place_plan")
    assert plan["pick_px"] == {"left": [40, 60], "right": [120, 60]}
    flush_overlays()
    assert (tmp_path / plan["overlay"]).is_file() and plan["overlay"].endswith("_a1.png")
    assert py_trees.blackboard.Blackboard.get("/skills/last_plan")["node"] == "fold sleeves"


def test_overshoot_releases_beyond_the_place_along_the_carry(fake_robot, down_frame, maps):
    robot = fake_robot(frame=down_frame())
    params = {"pick": "grasp_sleeve", "place": "put_hem", "arm": "both", "overshoot": 0.05}
    skill, _ = make(robot, params, maps)
    tick_until_done(skill, robot)
    assert skill.status == Status.SUCCESS, skill.reason
    lower = robot.log[6][1]  # carried -x from x 0.5 to the place at 0.1: released at 0.05
    np.testing.assert_allclose(lower["left"].position, [0.05, 0.4, 0.02])
    np.testing.assert_allclose(lower["right"].position, [0.05, -0.4, 0.02])


def test_a_short_carry_lays_on_a_low_arc(fake_robot, down_frame, blobs):
    # a re-do of a nearly met fold: 4 cm of carry (rows 60 -> 64 at 1 cm per pixel); the arc's
    # top is lift_ratio 0.5 x 0.04 = 0.02 m, not the lift_height floor 0.08 m of a full fold
    robot = fake_robot(frame=down_frame())
    maps = {"grasp_sleeve": blobs([(40, 60), (120, 60)]), "put_hem": blobs([(40, 64), (120, 64)])}
    skill, _ = make(robot, {"pick": "grasp_sleeve", "place": "put_hem", "arm": "both"}, maps)
    tick_until_done(skill, robot)
    assert skill.status == Status.SUCCESS, skill.reason
    lift, lower = robot.log[4][1], robot.log[6][1]
    top = 0.02 * np.sin(np.pi / 3)
    np.testing.assert_allclose(lift["left"].position, [0.49, 0.4, 0.004 + 0.25 * 0.016 + top])
    np.testing.assert_allclose(lower["left"].position, [0.46, 0.4, 0.02])


def test_no_region_fails_with_its_reason_and_moves_nothing(fake_robot, down_frame, maps):
    robot = fake_robot(frame=down_frame())
    maps = {"grasp_sleeve": np.zeros((120, 160), np.float32), "put_hem": maps["put_hem"]}
    skill, ctx = make(robot, {"pick": "grasp_sleeve", "place": "put_hem", "arm": "both"}, maps)
    tick_until_done(skill, robot)
    assert skill.status == Status.FAILURE
    assert skill.reason.startswith("pick: no region found")
    assert robot.log == []
    assert ctx.journal.events[-1][0] == "skill_failure"
    assert ctx.journal.events[-1][1]["kind"] == "no_target"


def test_a_slipped_grasp_is_retried_after_looking_again(fake_robot, down_frame, maps):
    robot = fake_robot(frame=down_frame())
    skill, ctx = make(robot, {"pick": "grasp_sleeve", "place": "put_hem", "arm": "left"}, maps)
    slipped = []

    original = robot.move_poses

    def move_poses(targets, *, linear=False):
        handle = original(targets, linear=linear)
        lifts = [e for e in robot.log if e[0] == "move_poses"]
        if len(lifts) == 3 and not slipped:  # the first lift: the cloth slips out
            robot.holding["left"] = False
            slipped.append(True)
        return handle

    robot.move_poses = move_poses
    tick_until_done(skill, robot)
    assert skill.status == Status.SUCCESS, skill.reason
    names = [e for e, _ in ctx.journal.events]
    assert names.count("grasp_retry") == 1 and names.count("pick_place_plan") == 2
    retry = next(d for e, d in ctx.journal.events if e == "grasp_retry")
    assert retry["reason"] == "lift: grasp lost (left) after the lift"
    assert retry["kind"] == FailureKind.GRASP_LOST == "grasp_lost"
    assert ctx.perception.calls == ["grasp_sleeve", "put_hem"] * 2  # perceived again


def test_grasp_lost_twice_fails_after_the_attempts(fake_robot, down_frame, maps):
    robot = fake_robot(frame=down_frame())
    skill, _ = make(
        robot, {"pick": "grasp_sleeve", "place": "put_hem", "arm": "right", "attempts": 2}, maps
    )
    original = robot.set_gripper

    def never_holds(arm, close):
        handle = original(arm, close)
        robot.holding[arm] = False
        return handle

    robot.set_gripper = never_holds
    tick_until_done(skill, robot)
    assert skill.status == Status.FAILURE
    assert skill.reason == "attempt 2: lift: grasp lost (right) after the lift"
    assert skill.failure.kind is FailureKind.GRASP_LOST


def test_unreachable_target_fails_naming_the_step(fake_robot, down_frame, maps):
    robot = fake_robot(frame=down_frame(), unreachable_below_x=0.2)
    skill, _ = make(robot, {"pick": "grasp_sleeve", "place": "put_hem", "arm": "both"}, maps)
    tick_until_done(skill, robot)
    assert skill.status == Status.FAILURE
    assert "carry: IK found no solution" in skill.reason


def test_halt_cancels_the_running_motion(fake_robot, down_frame, maps):
    robot = fake_robot(frame=down_frame(), spins_per_motion=10)
    skill, _ = make(robot, {"pick": "grasp_sleeve", "place": "put_hem", "arm": "both"}, maps)
    for _ in range(5):  # camera, pick heatmap, place heatmap, plan: the approach is running
        skill.tick_once()
    assert skill.status == Status.RUNNING and skill.sequence.step == "approach"
    skill.stop(Status.INVALID)
    assert robot.handles[-1].cancelled


def test_params_are_checked_when_built():
    with pytest.raises(SkillError, match="did you mean 'grasp_sleeve'"):
        PickPlace.Params(pick="grasp_sleve", place="put_hem")


def test_perception_is_spread_over_ticks(fake_robot, down_frame, maps):
    robot = fake_robot(frame=down_frame())
    skill, ctx = make(robot, {"pick": "grasp_sleeve", "place": "put_hem", "arm": "both"}, maps)
    seen = []
    for _ in range(4):
        skill.tick_once()
        seen.append((list(ctx.perception.calls), len(robot.log)))
    # tick 1: the camera frame; 2: one heatmap; 3: the other; 4: the plan and the approach
    both = ["grasp_sleeve", "put_hem"]
    assert seen == [([], 0), (["grasp_sleeve"], 0), (both, 0), (both, 1)]


def test_arms_that_would_meet_act_one_after_the_other(fake_robot, down_frame, blobs):
    robot = fake_robot(frame=down_frame(f=400.0))  # 2.5 mm per pixel on the table
    # cuffs 0.2 m apart, to spots 0.1 m apart each side of the centre line: grippers would touch
    maps = {
        "grasp_sleeve": blobs([(40, 60), (120, 60)]),
        "put_center": blobs([(60, 60), (100, 60)]),
    }
    skill, ctx = make(robot, {"pick": "grasp_sleeve", "place": "put_center", "arm": "both"}, maps)
    tick_until_done(skill, robot)
    assert skill.status == Status.SUCCESS, skill.reason
    plan = next(d for e, d in ctx.journal.events if e == "pick_place_plan")
    assert plan["sequential"] and plan["arm_gap_m"] == pytest.approx(0.1)
    movers = [tuple(e[1]) for e in robot.log if e[0] == "move_poses"]
    assert movers == [("left",)] * 6 + [("right",)] * 6
    steps = [d["step"] for e, d in ctx.journal.events if e == "motion_step"]
    assert steps[0] == "left approach" and steps[10] == "right approach"


def test_two_arms_laying_one_edge_keep_apart_however_close_the_places(
    fake_robot, down_frame, blobs
):
    # shoulders 0.2 m apart (80 px at 2.5 mm) onto two spots 36 px apart (a hem's visible
    # halves): within cos 0.8 of each other, so the edge moves rigidly and the arms stay 0.2 m
    # apart; the place points alone (0.09 m at the end) would have sent them one at a time
    robot = fake_robot(frame=down_frame(f=400.0))
    shoulders, hem = blobs([(40, 30), (120, 30)]), blobs([(62, 110), (98, 110)])
    maps = {"grasp_shoulder": shoulders, "put_hem": hem}
    skill, ctx = make(robot, {"pick": "grasp_shoulder", "place": "put_hem", "arm": "both"}, maps)
    tick_until_done(skill, robot)
    assert skill.status == Status.SUCCESS, skill.reason
    plan = next(d for e, d in ctx.journal.events if e == "pick_place_plan")
    assert "sequential" not in plan and plan["arm_gap_m"] == pytest.approx(0.2)
    movers = [tuple(e[1]) for e in robot.log if e[0] == "move_poses"]
    assert movers == [("left", "right")] * 6


def test_a_refused_two_arm_motion_is_redone_one_arm_at_a_time(fake_robot, down_frame, maps):
    reason = "motion of ['left', 'right'] refused: left_palm and right_palm would come within 0 mm"
    refused = Failure(FailureKind.COLLISION, reason, ("left_palm", "right_palm"))
    robot = fake_robot(frame=down_frame(), fail_next={"move_poses": refused})
    skill, ctx = make(
        robot, {"pick": "grasp_sleeve", "place": "put_hem", "arm": "both", "attempts": 1}, maps
    )
    tick_until_done(skill, robot)
    assert skill.status == Status.SUCCESS, skill.reason
    names = [e for e, _ in ctx.journal.events]
    assert names.count("sequential_retry") == 1 and names.count("pick_place_plan") == 2
    plans = [d for e, d in ctx.journal.events if e == "pick_place_plan"]
    assert "sequential" not in plans[0] and plans[1]["sequential"] and plans[1]["attempt"] == 1
    retry = next(d for e, d in ctx.journal.events if e == "sequential_retry")
    assert retry["kind"] == "collision"


def test_a_failure_is_retried_by_its_kind_not_its_words(fake_robot, down_frame, maps):
    # the backend's handle says "grasp lost" but is a fault: nothing to retry
    words = Failure(FailureKind.FAULT, "grasp lost: EGM feedback missing")
    robot = fake_robot(frame=down_frame(), fail_next={"move_poses": words})
    skill, ctx = make(robot, {"pick": "grasp_sleeve", "place": "put_hem", "arm": "left"}, maps)
    tick_until_done(skill, robot)
    assert skill.status == Status.FAILURE and skill.failure.kind is FailureKind.FAULT
    assert skill.reason == "attempt 1: approach: grasp lost: EGM feedback missing"
    names = [e for e, _ in ctx.journal.events]
    assert "grasp_retry" not in names and names.count("pick_place_plan") == 1
    failure = ctx.journal.events[-1]
    assert failure[0] == "skill_failure" and failure[1]["kind"] == "fault"
    # a slip the handle reports in other words is retried: its kind is grasp_lost
    slip = Failure(FailureKind.GRASP_LOST, "the cloth fell", ("left",))
    robot = fake_robot(frame=down_frame(), fail_next={"move_poses": slip})
    skill, ctx = make(robot, {"pick": "grasp_sleeve", "place": "put_hem", "arm": "left"}, maps)
    tick_until_done(skill, robot)
    assert skill.status == Status.SUCCESS, skill.reason
    retry = next(d for e, d in ctx.journal.events if e == "grasp_retry")
    assert retry == {
        "node": "fold sleeves",
        "attempt": 1,
        "reason": "approach: the cloth fell",
        "kind": "grasp_lost",
    }


def test_a_table_collision_is_not_redone_one_arm_at_a_time(fake_robot, down_frame, maps):
    table = Failure(
        FailureKind.COLLISION, "left_finger_a would go below", ("left_finger_a", "table")
    )
    robot = fake_robot(frame=down_frame(), fail_next={"move_poses": table})
    skill, ctx = make(
        robot, {"pick": "grasp_sleeve", "place": "put_hem", "arm": "both", "attempts": 1}, maps
    )
    tick_until_done(skill, robot)
    assert skill.status == Status.FAILURE and skill.failure.kind is FailureKind.COLLISION
    assert "sequential_retry" not in [e for e, _ in ctx.journal.events]


def test_straps_carried_across_the_hem_line_keep_their_own_columns(fake_robot, down_frame, blobs):
    # picks 3 px (3 cm) apart in height, 40 px apart across; the hem halves at row 100. Across:
    # each arm straight down its own column to the hem line, x 0.5 - 0.4 = 0.1 (rows at 1 cm);
    # one shift across the tilted pick line would drag both sideways by the same 0.4 x 3/40
    robot = fake_robot(frame=down_frame())
    maps = {"grasp_sleeve": blobs([(60, 60), (100, 63)]), "put_hem": blobs([(40, 100), (120, 100)])}
    params = {"pick": "grasp_sleeve", "place": "put_hem", "arm": "both", "carry": "across"}
    params |= {"yaw_deg": 90.0, "min_arm_gap": 0.06}
    skill, _ = make(robot, params, maps)
    tick_until_done(skill, robot)
    assert skill.status == Status.SUCCESS, skill.reason
    descend, lower = robot.log[1][1], robot.log[6][1]
    np.testing.assert_allclose(lower["left"].position, [0.1, 0.2, 0.02], atol=1e-9)
    np.testing.assert_allclose(lower["right"].position, [0.1, -0.2, 0.02], atol=1e-9)
    # yaw 90: the TCP x axis along world y, the palm's 13 cm along x, both arms at once
    np.testing.assert_allclose(descend["left"].rotation[:, 0], [0, 1, 0], atol=1e-9)
    assert [e[0] for e in robot.log].count("move_joints") == 1
