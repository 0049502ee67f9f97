"""``tracer-bt scene``: renders a scene with its GT overlays and prints its description."""

import argparse
import json

import cv2
import numpy as np
from tracer_bt.robots.world import cli


def _run(argv):
    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    return cli.main(parser.parse_args(argv))


def test_scene_writes_a_contact_sheet_and_describes_it(tmp_path, capsys):
    out = tmp_path / "scene.png"
    code = _run(
        [
            "towel",
            "--texture",
            "plaid",
            "--seed",
            "3",
            "--out",
            str(out),
            "--cell",
            "fixture",
            "--settle",
            "0.1",
        ]
    )
    assert code == 0
    image = cv2.imread(str(out))
    assert image is not None and image.shape[0] >= 480 and image.shape[1] == 960
    info = json.loads(capsys.readouterr().out)
    assert info["object"] == "towel" and info["seed"] == 3 and info["texture"] == "plaid"
    assert "final_fold" in info["measures"]


def test_scene_rejects_unknown_names(tmp_path, capsys):
    assert _run(["towl", "--out", str(tmp_path / "x.png"), "--cell", "fixture"]) == 2
    assert "did you mean 'towel'" in capsys.readouterr().out


def test_scene_samples_give_frames_masks_and_heatmaps():
    from tracer_bt.robots.world.samples import scene_samples

    samples = list(scene_samples(["towel"], [0, 1], texture="dots", cell="fixture", settle=0.1))
    assert [(s.object_name, s.seed) for s in samples] == [("towel", 0), ("towel", 1)]
    for s in samples:
        assert s.mask.shape == s.frame.depth.shape and s.mask.sum() > 1000
        assert set(s.heatmaps) == {
            "grasp_shoulder",
            "hang",
            "pick",
            "place",
            "put_center",
            "put_hem",
        }
        assert all(not h[~s.mask].any() and h.max() > 0.7 for h in s.heatmaps.values())
    assert not np.array_equal(samples[0].frame.rgb, samples[1].frame.rgb)
