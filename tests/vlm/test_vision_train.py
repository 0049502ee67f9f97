"""The vision network's training pieces: class weights worked out by hand, the mirrored pass."""

import numpy as np
import pytest
import torch
from tracer_bt.perception.vlm.vision_features import CHANNELS, GRID, N_SCALARS
from tracer_bt.perception.vlm.vision_model import HEADS, build_net, probabilities
from tracer_bt.perception.vlm.vision_train import _loss, train


def test_rare_answers_weigh_more():
    target = torch.tensor([0, 0, 0, 1, -1, -1])  # three yes, one no, two states without the topic
    w = _loss(target, 2, 0.5).weight.numpy()
    raw = np.array([3**-0.5, 1.0])
    assert w == pytest.approx(raw * 2 / raw.sum(), rel=1e-6)  # mean 1 over the classes seen
    assert _loss(target, 2, 0.0).weight.numpy() == pytest.approx([1.0, 1.0])
    # a class never seen gets no weight (and does not dilute the others)
    assert _loss(torch.tensor([0, 0]), 3, 0.5).weight.numpy() == pytest.approx([1.0, 0.0, 0.0])


def test_the_answer_of_a_scene_and_of_its_mirror_is_the_same():
    torch.manual_seed(3)
    net = build_net(N_SCALARS).eval()
    rng = np.random.default_rng(0)
    grid = rng.random((2, CHANNELS, GRID, GRID), dtype=np.float32)
    scalars = rng.random((2, N_SCALARS), dtype=np.float32)
    p = probabilities(net, grid, scalars)
    q = probabilities(net, np.ascontiguousarray(grid[..., ::-1]), scalars)
    assert set(p) == set(HEADS)
    for topic in HEADS:
        assert p[topic].shape == (2, len(HEADS[topic]))
        assert p[topic].sum(axis=1) == pytest.approx([1.0, 1.0], rel=1e-5)
        assert p[topic] == pytest.approx(q[topic], abs=1e-6)


@pytest.mark.slow
def test_training_learns_a_footprint_rule_and_keeps_its_width():
    """Large sheets are 'folded: no', half-size ones 'yes': learnt in 150 batches."""
    rng = np.random.default_rng(1)
    grids = np.zeros((32, CHANNELS, GRID, GRID), np.float32)
    truths = []
    for i in range(32):
        folded = i % 2 == 1
        rows = 8 if folded else 16
        r0, c0 = rng.integers(8, 14), rng.integers(8, 14)
        grids[i, 0, r0 : r0 + rows, c0 : c0 + 16] = 1.0
        grids[i, 1, r0 : r0 + rows, c0 : c0 + 16] = 0.12 if folded else 0.06
        truths.append({"category": "towel", "final_fold": "yes" if folded else "no"})
    scalars = np.zeros((32, N_SCALARS), np.float32)
    scalars[:, 0] = grids[:, 0].sum(axis=(1, 2)) * 0.025**2 * 10  # the footprint area, as features
    net = train(grids, scalars, truths, steps=150, widths=(4, 8, 8, 16), log=lambda *_: None)
    assert net.joint[0].out_features == 16
    p = probabilities(net, grids, scalars)["final_fold"]
    answers = np.where(p[:, HEADS["final_fold"].index("yes")] > 0.5, "yes", "no")
    assert (answers == [t["final_fold"] for t in truths]).mean() >= 0.9


def test_validation_is_every_kth_seed_whole():
    from tracer_bt.perception.vlm.vision_tables import split

    seeds = [100, 100, 104, 104, 105, 109, 300, 304]
    g = np.arange(len(seeds), dtype=np.float32).reshape(-1, 1, 1, 1)
    s = np.zeros((len(seeds), 1), np.float32)
    truths = [{"category": "towel"}] * len(seeds)
    metas = [{"seed": seed, "step": f"step {i}"} for i, seed in enumerate(seeds)]
    train_part, val_part = split((g, s, truths, metas), 5)
    assert [m["seed"] for m in val_part[3]] == [104, 104, 109, 304]  # seed % 5 == 4, every step
    assert val_part[0].ravel().tolist() == [2, 3, 5, 7]
    assert [m["seed"] for m in train_part[3]] == [100, 100, 105, 300]
    assert len(split((g, s, truths, metas), 0)[1][3]) == 0  # 0: no validation


def test_only_grippers_in_view_are_painted_out():
    from tracer_bt.perception.vlm.vision_tables import GRIPPER_RADIUS, gripper_capsules

    meta = {"grippers": {"left": [0.5, 0.1, 0.3], "right": [0.0, -0.6, 1.5]}}  # right parked
    (capsule,) = gripper_capsules(meta)
    assert capsule[0].tolist() == [0.5, 0.1, 0.3]
    assert capsule[1].tolist() == pytest.approx([0.5, 0.1, 0.36])
    assert capsule[2] == GRIPPER_RADIUS
    assert gripper_capsules({"grippers": {}}) == [] and gripper_capsules({}) == []


def test_states_a_run_recorded_are_also_scored_on_the_question_asked(monkeypatch):
    import tracer_bt.perception.vlm.vision_scores as vs

    def predict(net, grids, scalars):  # every head sure of its first class, cuffs as given
        out = []
        for cuffs in (0.9, 0.1, 0.6):  # P(yes)
            p = {t: {c: float(i == 0) for i, c in enumerate(cl)} for t, cl in HEADS.items()}
            p["cuffs_at_hem"] = {"yes": cuffs, "no": 1 - cuffs}
            out.append(p)
        return out

    monkeypatch.setattr(vs, "predict", predict)
    truths = [{"category": "cloth_hat", "cuffs_at_hem": "yes"}] * 2 + [
        {"category": "cloth_hat", "cuffs_at_hem": "no"}
    ]
    metas = [{"step": f"ask cuffs_at_hem {k}"} for k in (4, 5, 6)]
    acc = vs.evaluate(None, None, None, truths, metas)
    assert acc["asked"] == {"cuffs_at_hem": pytest.approx(1 / 3)}
    assert acc["counts"]["asked"] == {"cuffs_at_hem": 3} and acc["asked_all"] == 1 / 3
    assert acc["asked_errors"] == {"cuffs_at_hem": {"false_yes": 1, "false_no": 1}}
    # "yes" only from 0.7: the 0.6 reads "no" (right), the 0.9 stays "yes"
    acc = vs.evaluate(None, None, None, truths, metas, {"cuffs_at_hem": 0.7})
    assert acc["asked_errors"] == {"cuffs_at_hem": {"false_yes": 0, "false_no": 1}}
    assert acc["asked"] == {"cuffs_at_hem": pytest.approx(2 / 3)}
    unasked = vs.evaluate(None, None, None, truths, [{"step": "initial"}] * 3)
    assert "asked" not in unasked and "asked_errors" not in unasked


def test_a_threshold_moves_only_the_yes_no_choice_it_names():
    from tracer_bt.perception.vlm.vision_model import choose

    p = {"yes": 0.6, "no": 0.2}  # P(yes) of the two: 0.75
    assert choose("final_fold", p, ("yes", "no")) == "yes"
    assert choose("final_fold", p, ("yes", "no"), {"final_fold": 0.74}) == "yes"
    assert choose("final_fold", p, ("yes", "no"), {"final_fold": 0.76}) == "no"
    assert choose("hood", p, ("yes", "no"), {"final_fold": 0.9}) == "yes"
    assert choose("final_fold", p, ("no",), {"final_fold": 0.1}) == "no"  # one allowed answer
    # an object's own threshold comes first, the topic's holds for the others
    table = {"final_fold:short_T-shirt": 0.8, "final_fold": 0.5}
    assert choose("final_fold", p, ("yes", "no"), table, "short_T-shirt") == "no"
    assert choose("final_fold", p, ("yes", "no"), table, "cloth_hat") == "yes"
    assert choose("final_fold", p, ("yes", "no"), {"final_fold:towel": 0.8}, None) == "yes"


def test_yes_thresholds_are_checked():
    from tracer_bt.perception.vlm.vision_scores import yes_thresholds

    assert yes_thresholds(["final_fold=0.7", "final_fold:short_T-shirt=0.8"]) == {
        "final_fold": 0.7,
        "final_fold:short_T-shirt": 0.8,
    }
    with pytest.raises(ValueError, match=r"'short_T-shrt' is not a category; did you mean"):
        yes_thresholds(["final_fold:short_T-shrt=0.8"])
    with pytest.raises(ValueError, match=r"'final_folds' is not a yes / no topic; did you mean"):
        yes_thresholds(["final_folds=0.7"])
    with pytest.raises(ValueError, match="'sleeve' is not a yes / no topic"):
        yes_thresholds(["sleeve=0.7"])
    for bad in ("final_fold", "final_fold=1.2", "final_fold=x"):
        with pytest.raises(ValueError, match=r"expected TOPIC\[:CATEGORY\]=P, 0 < P < 1"):
            yes_thresholds([bad])


def test_thresholds_written_into_weights_keep_the_network(tmp_path):
    from tracer_bt.perception.vlm.vision_model import load_net
    from tracer_bt.perception.vlm.vision_train import save_weights, set_thresholds

    net = build_net(N_SCALARS, widths=(4, 4, 4, 8))
    path = tmp_path / "w.pt"
    save_weights(net, path, (4, 4, 4, 8), {"states": 3})
    set_thresholds(path, {"final_fold:short_T-shirt": 0.8})
    again, _, meta = load_net(path)
    assert meta == {"states": 3, "yes_thresholds": {"final_fold:short_T-shirt": 0.8}}
    for k, v in net.state_dict().items():
        assert torch.equal(again.state_dict()[k], v.half().float())
