"""Tiny dataset -> training (both stages, resume) -> evaluation -> ``--perception model``."""

import argparse
import json

import numpy as np
import pytest
from tracer_bt.perception import dataset_cli, eval_cli, train_cli
from tracer_bt.perception.dataset import build, load_manifest

pytestmark = pytest.mark.slow


def _run(module, argv):
    parser = argparse.ArgumentParser()
    module.add_arguments(parser)
    return module.main(parser.parse_args(argv))


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("aff")
    manifest = build(root / "ds", 2, objects=["towel", "tie"], quiet=True)
    return root, manifest


def test_tiny_dataset_has_gt_masks_and_a_manifest(tiny):
    root, manifest = tiny
    assert manifest["scenes"] == 2 and manifest["frames"] >= 2 and not manifest["errors"]
    assert load_manifest(root / "ds")["samples"] == manifest["samples"] > 0
    meta = manifest["frames_list"][0]
    with np.load(root / "ds" / meta["file"]) as z:
        assert z["rgb"].shape == (128, 128, 3) and z["cmask"].any()
        heat = z[f"heat_{meta['affordances'][0]}"]
        assert heat.shape == (224, 224) and heat.max() > 100
        outside = heat[z["gt_mask"] == 0].sum() / heat.sum()
        assert outside < 0.03  # GT on the object (crop resampling blurs its edge a little)
    assert meta["mask_iou"] > 0.8


def test_train_resume_evaluate_and_provider(tiny, tmp_path):
    root, _ = tiny
    data, run = str(root / "ds"), str(tmp_path / "run")
    common = ["--data", data, "--out", run, "--size", "32", "--batch", "2", "--quiet"]
    assert _run(train_cli, [*common, "--stage1-steps", "2", "--stage2-steps", "1"]) == 0
    first = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert _run(train_cli, [*common, "--stage1-steps", "2", "--stage2-steps", "2", "--resume"]) == 0
    import torch

    last = torch.load(tmp_path / "run" / "last.pt", weights_only=False)
    assert (last["stage"], last["step"]) == (2, 2)  # stage 2 went on from step 1
    again = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert again["seconds"]["stage1"] == first["seconds"]["stage1"]  # stage 1 was not rerun
    out = tmp_path / "eval.json"
    argv = ["--data", data, "--split", "train", "--checkpoint", f"{run}/model.pt",
            "--json", str(out), "--overlays", str(tmp_path / "ov"), "--limit", "4"]  # fmt: skip
    assert _run(eval_cli, argv) == 0
    res = json.loads(out.read_text())["train"]
    assert {"scbr", "scbr+icrf 2x2", "scbr+icrf 2x2 +post", "distance"} <= set(res)
    for key in ("kld", "sim", "nss", "overflow", "fragmentation"):
        assert np.isfinite(res["scbr+icrf 2x2"]["mean"][key])
        assert np.isfinite(res["scbr+icrf 2x2 +post"]["mean"][key])
    assert (tmp_path / "ov" / "train" / "overlays.png").is_file()

    from tracer_bt.perception.provider import ModelAffordance
    from tracer_bt.robots.world.samples import build_scene

    from tracer_bt.errors import PerceptionError

    world, frame, close = build_scene("towel", seed=5, texture="solid")
    try:
        heat = ModelAffordance(None, checkpoint=f"{run}/model.pt").predict(frame, "pick", "towel")
        assert heat.shape == frame.depth.shape and 0 <= heat.min() <= heat.max() <= 1
        with pytest.raises(PerceptionError, match="did you mean 'towel'"):
            ModelAffordance(None, checkpoint=f"{run}/model.pt").predict(frame, "pick", "towl")
    finally:
        close()


def test_verbs_refuse_bad_input(tmp_path, capsys):
    assert _run(train_cli, ["--data", str(tmp_path / "none"), "--out", str(tmp_path)]) == 2
    assert "no manifest" in capsys.readouterr().out
    assert _run(dataset_cli, ["--out", str(tmp_path), "--n", "1", "--objects", "towl"]) == 2
    assert "did you mean 'towel'" in capsys.readouterr().out
    assert _run(eval_cli, ["--checkpoint", str(tmp_path / "x.pt")]) == 2
