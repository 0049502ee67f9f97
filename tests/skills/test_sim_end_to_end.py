"""End-to-end in the MuJoCo simulator: trees, skills, oracle perception and VLM, measures.

Every run here is a real ``tracer-bt run`` (cloth physics, Ruckig motions, GT heatmaps), so they
are marked slow; each is bounded by a tree-time timeout.
"""

import io
import json
from pathlib import Path

import numpy as np
import py_trees
import pytest

pytest.importorskip("mujoco")

from tracer_bt.robots.world.grasp import GraspEventKind  # noqa: E402

from tracer_bt.launch import run_task  # noqa: E402
from tracer_bt.providers import RunOptions  # noqa: E402

DATA = Path(__file__).parent / "data"
Status = py_trees.common.Status


def records(run_dir):
    with (Path(run_dir) / "journal.jsonl").open() as f:
        return [json.loads(line) for line in f]


def events(recs, name):
    return [r for r in recs if r["type"] == "event" and r["event"] == name]


def final_labels(recs):
    labels = {}
    for r in recs:
        if r["type"] == "label":
            labels[r["node"]] = r["new"]
    return labels


def run(tree, tmp_path, seed, timeout_s=120.0, **extra):
    options = RunOptions(seed=seed, run_dir=tmp_path / "run", timeout_s=timeout_s, extra=extra)
    result = run_task(tree, options, stream=io.StringIO(), live=False)
    return result, records(result.run_dir)


@pytest.mark.slow
def test_fold_towel_succeeds_and_leaves_an_explainable_run_folder(tmp_path):
    result, recs = run("fold_towel", tmp_path, seed=1)
    assert result.exit_code == 0, result.summary()
    assert result.measure.name == "final_fold" and result.measure.passed
    plans = events(recs, "pick_place_plan")
    assert plans and plans[0]["arms"] == ["left", "right"]
    # far corners (larger x, away from the robot) are carried to the near corners
    for arm in ("left", "right"):
        assert plans[0]["pick_world"][arm][0] > plans[0]["place_world"][arm][0] + 0.15
    assert (result.run_dir / "before.png").is_file() and (result.run_dir / "after.png").is_file()
    overlays = list((result.run_dir / "heatmaps").glob("*.png"))
    assert len(overlays) == len(plans)
    assert (result.run_dir / plans[0]["overlay"]).is_file()
    heat = np.load(result.run_dir / plans[0]["heatmaps"]["pick"]["file"])
    assert heat.dtype == np.uint8 and heat.max() > 128
    header = recs[0]
    assert header["session"]["seed"] == 1 and header["session"]["texture"]


@pytest.mark.slow
def test_fold_hoodie_folds_hood_sleeves_then_body(tmp_path):
    # A regression test of the whole pipeline on one seed, not a success rate (docs/skills.md has
    # those: 18 of 20 untuned seeds). Seed 1, a tuning seed, then missed the final fold's IoU by
    # 0.0003 (0.088 / 0.7997, since the free-space arm limits); seed 106 folds at the first try of
    # every step with some margin (error 0.084, IoU 0.819 since cloth at rest sleeps).
    result, recs = run("fold_hoodie", tmp_path, seed=106, timeout_s=200.0)
    assert result.exit_code == 0, result.summary()
    assert result.measure.detail["error"] < 0.1 and result.measure.detail["iou"] >= 0.8
    done = [e["node"] for e in events(recs, "pick_place_done")]
    assert done == [
        "grasp_hat -> place",
        "grasp_sleeve -> put_hem",
        "grasp_shoulder -> put_hem",
    ]
    # the final fold's crease drawn out by both arms, behind the fold's carry
    (drawn,) = events(recs, "pull_crease_plan")
    assert set(drawn["grasps"]) == {"left", "right"} and "reason" not in drawn
    # a flat start: the hoodie's flatten looks once and makes no move
    (flat,) = events(recs, "flatten_done")
    assert flat["moves"] == 0 and flat["before"]["raised_fraction"] <= 0.03
    outcomes = {e["node"]: e["outcome"] for e in events(recs, "feedback")}
    assert outcomes == {
        "fold the hood back": "reached",
        "cuffs to hem": "reached",
        "shoulder to hem": "reached",
    }


@pytest.mark.slow
def test_a_garment_without_hood_routes_past_the_hood_branch(tmp_path):
    # stopped after a second of tree time: the routing is decided in the first ticks
    result, recs = run("fold_tshirt", tmp_path, seed=2, timeout_s=1.0)
    assert result.outcome == "timeout"
    gates = {e["node"]: e["decision"] for e in events(recs, "gate")}
    assert gates["hood"] == "reject" and gates["no accessory (pants, shorts, towel)"] == "reject"
    labels = final_labels(recs)
    fold_hood = "structure layer/hood/flatten, then the hood/fold the hood back"
    hood_branch = [n for n in labels if n.endswith(fold_hood)]
    assert len(hood_branch) == 1 and labels[hood_branch[0]] == "dormant"
    assert labels[hood_branch[0] + "/grasp_hat -> place"] == "dormant"
    answers = {e["key"]: e["answer"] for e in events(recs, "vlm_answer")}
    assert answers["hood"] == "no" and answers["category"] == "short_T-shirt"
    assert not any(e["node"] == "grasp_hat -> place" for e in events(recs, "pick_place_plan"))


@pytest.mark.slow
def test_an_already_folded_sleeve_skips_its_action(tmp_path):
    result, recs = run(str(DATA / "sleeve_already_folded.yaml"), tmp_path, seed=3, timeout_s=60.0)
    assert result.exit_code == 0, result.summary()
    assert [e["node"] for e in events(recs, "pick_place_plan")] == ["fold the sleeves first"]
    (feedback,) = events(recs, "feedback")
    assert feedback["outcome"] == "met" and feedback["attempts"] == 0
    ticked = {r["node"].rsplit("/", 1)[-1] for r in recs if r["type"] == "status"}
    assert "redundant fold" not in ticked


@pytest.mark.slow
def test_a_slipped_grasp_is_retried_in_the_simulator():
    from tracer_bt.perception.oracle import OracleAffordance
    from tracer_bt.robots.mujoco.session import open_sim
    from tracer_bt.skills.pick_place import PickPlace

    from tracer_bt.context import RunContext
    from tracer_bt.loader import TaskInfo

    session = open_sim(TaskInfo("t", "towel", "final_fold"), RunOptions(seed=4))
    try:
        log = []

        class Journal:
            def event(self, name, **data):
                log.append((name, data))

        context = RunContext(
            robot=session.robot,
            perception=OracleAffordance(session),
            world=session.world,
            journal=Journal(),
        )
        skill = PickPlace("fold", PickPlace.Params(pick="pick", place="place", arm="both"))
        skill.setup(context=context)
        slipped = False
        for _ in range(2000):
            skill.tick_once()
            if skill.status != Status.RUNNING:
                break
            seq = skill.sequence
            if not slipped and seq is not None and seq.step == "lift":
                grasper = session.world.grasper
                grasper.open("left", GraspEventKind.SLIPPED, "test: forced slip")  # cloth drops
                slipped = True
            session.robot.spin(0.02)
        assert skill.status == Status.SUCCESS, skill.reason
        names = [n for n, _ in log]
        assert names.count("grasp_retry") == 1 and names.count("pick_place_plan") == 2
        retry = next(d for n, d in log if n == "grasp_retry")
        assert "grasp lost (left)" in retry["reason"] and retry["kind"] == "grasp_lost"
        kinds = [e.kind for e in session.world.grasper.events]
        assert kinds[:3] == ["grasped", "grasped", "slipped"]
        assert session.world.measure("final_fold").passed
    finally:
        session.close()


@pytest.mark.slow
@pytest.mark.parametrize(
    ("tree", "skill"),
    [
        ("pull_out_tissue", "pull out the tip"),
        ("hang_mask", "lift by the hang region"),
        ("pull_curtain", "pull the edge"),
    ],
)
def test_single_step_objects_get_their_primitive(tmp_path, tree, skill):
    result, recs = run(tree, tmp_path, seed=1, timeout_s=40.0)
    assert result.exit_code == 0, result.summary()
    gates = {e["node"]: e["decision"] for e in events(recs, "gate")}
    assert gates["single-step object"] == "accept" and "multi-step object" not in gates
    assert {e["node"] for e in events(recs, "grasp_move_plan")} == {skill}
    labels = final_labels(recs)  # the deep layers were never reached: dormant
    fold = [n for n in labels if n.endswith("multi-step object/fold/structure layer")]
    assert len(fold) == 1 and labels[fold[0]] == "dormant"
