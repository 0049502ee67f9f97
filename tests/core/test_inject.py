"""Fault injection: specs, and each fault ending in its defined outcome with the arms stopped."""

import json
from pathlib import Path

import numpy as np
import pytest

import tracer_bt.testing  # noqa: F401  (registers the test-double skills)
from tracer_bt.cli import main
from tracer_bt.errors import TreeLoadError
from tracer_bt.failures import FailureKind
from tracer_bt.inject import FaultSpec, InjectError, Injector, parse_fault
from tracer_bt.loader import load_tree
from tracer_bt.protocols import VLMQuery
from tracer_bt.tacot.asking import UnusableReply, ask_checked
from tracer_bt.testing import FakeRobot, ScriptedVLM

DATA = Path(__file__).parent / "data"
SLOW = str(DATA / "slow_task.yaml")
SCRIPTED = str(DATA / "scripted_task.yaml")


def test_specs_parse_and_bad_ones_say_what_is_wrong():
    assert parse_fault("estop@1.5") == FaultSpec("estop", None, 1.5)
    assert parse_fault("egm_loss=0.3") == FaultSpec("egm_loss", 0.3, 0.0)
    assert parse_fault("egm_loss") == FaultSpec("egm_loss", 0.4, 0.0)  # the default strength
    with pytest.raises(InjectError, match="unknown fault 'estpo'; did you mean 'estop'"):
        parse_fault("estpo@1")
    with pytest.raises(InjectError, match="takes no value"):
        parse_fault("estop=3")
    with pytest.raises(InjectError, match=r"probability in \[0, 1\)"):
        parse_fault("egm_loss=1.5")
    with pytest.raises(InjectError, match="must be numbers"):
        parse_fault("estop@soon")


def run(tmp_path, capsys, *args, tree=SLOW):
    run_dir = tmp_path / "run"
    code = main(["run", tree, "--backend", "fake", "--vlm", "scripted", "--perception", "none",
                 "--quiet", "--run-dir", str(run_dir), *args])  # fmt: skip
    out = capsys.readouterr().out
    records = [json.loads(x) for x in (run_dir / "journal.jsonl").read_text().splitlines()]
    return code, out, records


def test_estop_fails_the_run_with_its_reason_in_every_trial(tmp_path, capsys):
    outcomes = []
    for trial in range(5):
        code, out, records = run(tmp_path / str(trial), capsys, "--inject", "estop@0.5")
        kinds = [r.get("event") or r["type"] for r in records]
        summary = records[-1]
        ok = (
            code == 1
            and "long move: emergency stop (injected at 0.50 s)" in summary["reason"]
            and "fault_injected" in kinds
            and summary["type"] == "summary"
        )
        outcomes.append(ok)
    assert outcomes == [True] * 5, outcomes
    assert "FAILURE (long move: emergency stop (injected at 0.50 s))" in out


def test_a_faults_block_in_the_tree_file_injects_too(tmp_path, capsys):
    tree = tmp_path / "with_faults.yaml"
    text = (
        Path(SLOW).read_text().replace("tree: slow_task", "tree: with_faults\nfaults: [estop@0.3]")
    )
    tree.write_text(text)
    assert load_tree(str(tree)).faults == (FaultSpec("estop", None, 0.3),)
    code, out, records = run(tmp_path, capsys, tree=str(tree))
    assert code == 1 and "emergency stop (injected at 0.30 s)" in records[-1]["reason"]
    tree.write_text(text.replace("estop@0.3", "estpo@0.3"))
    with pytest.raises(TreeLoadError, match="did you mean 'estop'"):
        load_tree(str(tree))


@pytest.mark.parametrize(
    ("fault", "reason"),
    [
        ("vlm_garbage", "ask category: VLM answered '\\x00garbage\\x00'"),
        ("vlm_timeout", "ask category: VLM failed: VLMError: VLM timed out after 0 s (injected)"),
    ],
)
def test_vlm_faults_fail_the_ask_cleanly(tmp_path, capsys, fault, reason):
    code, out, records = run(tmp_path, capsys, "--inject", fault, tree=SCRIPTED)
    assert code == 1 and reason in records[-1]["reason"], records[-1]["reason"]
    assert records[-1]["type"] == "summary"


def test_a_bad_inject_is_exit_2_before_anything_opens(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["run", SLOW, "--backend", "fake", "--inject", "estpo"]) == 2
    assert "did you mean 'estop'" in capsys.readouterr().err
    assert not (tmp_path / "runs").exists()


def test_ik_unreachable_refuses_pose_commands_with_its_kind():
    robot = Injector([parse_fault("ik_unreachable")]).wrap_robot(FakeRobot())
    h = robot.move_poses({"left": None})
    assert h.done and h.failure.kind == FailureKind.UNREACHABLE and "injected" in h.error
    assert robot.move_joints({"left": [0.1] * 6}).error is None  # joint moves still run


def test_grasp_slip_opens_closed_grippers_at_its_time():
    inner = FakeRobot()
    robot = Injector([parse_fault("grasp_slip@0.1")]).wrap_robot(inner)
    robot.set_gripper("left", True)
    for _ in range(4):
        robot.spin(0.02)
    assert inner.gripper_closed["left"]  # not yet: 0.08 s
    robot.spin(0.04)
    assert not inner.gripper_closed["left"] and ("set_gripper", ("left", False)) in inner.calls


def test_estop_brakes_and_refuses_until_the_end():
    inner = FakeRobot()
    robot = Injector([parse_fault("estop@0.1")]).wrap_robot(inner)
    h = robot.move_joints({"left": [3.0, 0, 0, 0, 0, 0]})
    for _ in range(10):
        robot.spin(0.02)
    assert ("stop", None) in inner.calls and h.done
    q = inner.q["left"].copy()
    robot.spin(0.1)
    np.testing.assert_array_equal(inner.q["left"], q)  # at rest
    refused = robot.move_joints({"left": [0.0] * 6})
    assert refused.failure.kind == FailureKind.FAULT and "emergency stop" in refused.error
    assert any("emergency stop" in f for f in robot.faults())


def test_perception_empty_and_vlm_wrappers():
    class Model:
        def predict(self, frame, affordance, object_name=None):
            return np.ones((4, 4), dtype=np.float32)

    inj = Injector([parse_fault("perception_empty"), parse_fault("vlm_garbage")])
    assert inj.wrap_perception(Model()).predict(None, "grasp").max() == 0.0
    vlm = inj.wrap_vlm(ScriptedVLM({"category": "towel"}))
    with pytest.raises(UnusableReply, match="asked 2 times"):
        ask_checked(vlm, VLMQuery("Which?", ("towel", "tissue"), "category"))
    assert inj.counts["vlm_garbage"] == 2 and inj.counts["perception_empty"] == 1
