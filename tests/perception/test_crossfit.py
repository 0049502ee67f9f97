"""Cross-fitted ICRF: folds by whole texture families, each sample's map from the model that
did not see it, a refiner conditioned on the camera mask and x0 that learns and loads back."""

from types import SimpleNamespace

import numpy as np
import pytest
import torch
from tracer_bt.perception.icrf_crossfit import (
    condition_planes,
    family_folds,
    out_of_fold_logits,
    refiner_condition,
    train_refiner,
)
from tracer_bt.perception.model import AffordanceNet, icrf_integrate
from tracer_bt.perception.predict import Predictor
from tracer_bt.perception.train import TrainConfig, save_model
from tracer_bt.perception.trainset import Samples

S = 16


def _samples(families: list[str], gt: np.ndarray | None = None) -> Samples:
    n = len(families)
    if gt is None:
        gt = np.zeros((n, S, S), np.float32)
    return Samples(
        rgb=np.zeros((n, S, S, 3), np.uint8), cmask=np.ones((n, S, S), np.uint8),
        frame=np.arange(n), affordance=np.zeros(n, int), obj=np.zeros(n, int), gt=gt,
        gt224=np.zeros((n, 224, 224), np.uint8), gt_mask=np.ones((n, 224, 224), np.uint8),
        meta=[{"family": f} for f in families],
    )  # fmt: skip


def test_folds_hold_whole_families_balanced_by_samples():
    s = _samples(["a"] * 5 + ["b"] * 3 + ["c"] * 2)
    folds = family_folds(s, 2)
    fams = [sorted({s.meta[i]["family"] for i in f}) for f in folds]
    assert fams == [["a"], ["b", "c"]]  # 5 against 3 + 2
    assert sorted(np.concatenate(folds).tolist()) == list(range(10))
    with pytest.raises(ValueError, match=r"3 folds need 3 texture families, got \['a'\]"):
        family_folds(_samples(["a"] * 4), 3)


def test_each_sample_gets_the_map_of_the_model_that_did_not_see_it():
    def model(value):
        def streams(image, mask, aff, obj):
            x = torch.full((image.shape[0], 1, S, S), value)
            return x, x + 2.0, None  # fused: value + 1

        return SimpleNamespace(net=SimpleNamespace(streams=streams))

    s = _samples(["a", "b", "a", "b"])
    folds = [np.array([0, 2]), np.array([1, 3])]
    x0 = out_of_fold_logits([model(10.0), model(20.0)], s, folds, batch=1)
    assert x0[:, 0, 0, 0].tolist() == [11.0, 21.0, 11.0, 21.0]


def test_condition_planes_and_their_names():
    mask, x0 = torch.ones(2, 1, S, S), torch.full((2, 1, S, S), -5.0)
    cond = refiner_condition("mask", None, mask, x0)
    assert cond.shape == (2, condition_planes("mask", 12), S, S)
    assert cond[:, 1].unique().tolist() == [-0.5]
    feats = torch.zeros(2, 12, S, S)
    assert refiner_condition("features", feats, mask, x0) is feats
    with pytest.raises(ValueError, match="refiner_input must be one of features, mask"):
        condition_planes("image", 12)


def test_mask_conditioned_refiner_learns_the_correction_and_loads_back(tmp_path):
    # stage 1 saw the square at a third of its height: x0 = logit 0 on it, -7 elsewhere
    gt = np.zeros((8, S, S), np.float32)
    gt[:, 4:12, 4:12] = 1.0
    s = _samples(["a"] * 8, gt)
    x0 = torch.where(torch.from_numpy(gt)[:, None] > 0, torch.tensor(0.0), torch.tensor(-7.0))
    config = TrainConfig(widths=(8, 16, 32), size=S, flow_form="exact", flow_keep=(-7.0, 4.0),
                         refiner_input="mask", stage2_steps=300, lr2=3e-3)  # fmt: skip
    refiner, summary = train_refiner(s, x0, config, 300, batch=4)
    assert summary["log"][-1]["mse"] < 0.5 * summary["log"][0]["mse"]
    cond = refiner_condition("mask", None, torch.ones(8, 1, S, S), x0)
    out = torch.sigmoid(icrf_integrate(refiner.eval(), x0, cond, 1, 1))
    inside = out[:, 0, 4:12, 4:12].mean().item()
    assert inside > 0.8  # from sigmoid(0) = 0.5 towards the GT's 1
    # a checkpoint with it loads with the same conditioning and runs ICRF
    path = tmp_path / "model.pt"
    save_model(path, AffordanceNet(15, 15, (8, 16, 32)), refiner, config)
    p = Predictor.load(path)
    assert p.refiner_input == "mask" and p.has_refiner
    heat = p.heatmaps(s.rgb[:2], s.cmask[:2], [0, 1], [0, 1], (2, 2))
    assert heat.shape == (2, S, S) and np.isfinite(heat).all()


def test_train_runs_the_crossfitted_stage2_and_resumes_past_it(tmp_path):
    from tracer_bt.perception.train import train

    rng = np.random.default_rng(0)
    gt = np.zeros((6, S, S), np.float32)
    gt[:, 4:12, 4:12] = 1.0
    s = _samples(["a", "b", "c"] * 2, gt)
    s.rgb[:] = rng.integers(0, 255, s.rgb.shape)
    config = TrainConfig(widths=(8, 16, 32), size=S, batch=2, stage1_steps=2, stage2_steps=2,
                         crossfit_folds=2, crossfit_steps=2, refiner_input="mask",
                         flow_form="exact")  # fmt: skip
    # stage 1 first with the default refiner, then stage 2 cross-fitted from its last.pt
    plain = dataclasses_replace(config, stage2_steps=0, crossfit_folds=0, refiner_input="features")
    train(None, tmp_path, plain, quiet=True, samples=s)
    mixed = dataclasses_replace(config, crossfit_mix=True)
    train(None, tmp_path, mixed, quiet=True, samples=s, resume=True)
    assert sorted(p.name for p in (tmp_path / "folds").iterdir()) == ["fold0", "fold1"]
    assert Predictor.load(tmp_path / "model.pt").refiner_input == "mask"
    last = torch.load(tmp_path / "last.pt", weights_only=False)
    assert (last["stage"], last["step"]) == (2, 2)
    stamp = (tmp_path / "folds" / "fold0" / "model.pt").stat().st_mtime_ns
    train(None, tmp_path, config, quiet=True, samples=s, resume=True)  # nothing left to do
    assert (tmp_path / "folds" / "fold0" / "model.pt").stat().st_mtime_ns == stamp
    with pytest.raises(ValueError, match="use refiner_input 'mask'"):
        train(None, tmp_path / "f", dataclasses_replace(config, refiner_input="features"),
              quiet=True, samples=s)  # fmt: skip


def dataclasses_replace(config, **kw):
    import dataclasses

    return dataclasses.replace(config, **kw)
