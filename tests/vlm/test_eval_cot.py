"""tracer-bt eval-cot: scores side by side, confusion PNGs, JSON; the verb is registered."""

import argparse
import json
import subprocess
import sys

import cv2
import pytest
from tracer_bt.perception.vlm import eval_cli
from tracer_bt.perception.vlm.cot_eval import path_topics, score


def test_path_and_scores_by_hand():
    hoodie = {"category": "cloth_hat", "hood": "yes", "sleeve": "long", "final_fold": "no"}
    assert path_topics(hoodie) == (
        "category",
        "hood",
        "hood_folded",
        "sleeve",
        "cuffs_at_hem",
        "final_fold",
    )
    assert path_topics({"category": "tissue"}) == ("category", "tissue_pulled")
    towel = {"category": "towel", "final_fold": "yes"}
    layers = {"category": "type", "final_fold": "finalization"}
    s = score(
        [
            (towel, {"category": "towel", "final_fold": "yes"}),
            (towel, {"category": "towel", "final_fold": "no"}),
            (towel, {"category": "shorts", "final_fold": None}),
        ],  # None: the ask failed
        layers,
    ).accuracy()
    assert s["per_question"] == {"category": 2 / 3, "final_fold": 1 / 3}
    assert s["per_layer"] == {"type": 2 / 3, "finalization": 1 / 3}
    assert s["whole_path"] == 1 / 3 and s["all_questions"] == 0.5


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    from tracer_bt.perception.vlm.scenes import scene_states
    from tracer_bt.perception.vlm.vision_data import save_states

    folder = tmp_path_factory.mktemp("states")
    save_states(
        list(scene_states(["towel"], [4], textures=["plaid"], max_steps=1)),
        folder / "towel-0004.npz",
    )
    return folder


def test_eval_cot_on_saved_states_side_by_side(saved, tmp_path, capsys):
    parser = argparse.ArgumentParser()
    eval_cli.add_arguments(parser)
    args = parser.parse_args(
        [
            "--vlm",
            "vision",
            "scripted",
            "--data",
            str(saved),
            "--json",
            str(tmp_path / "r.json"),
            "--out-dir",
            str(tmp_path / "png"),
        ]
    )
    assert eval_cli.main(args) == 0
    out = capsys.readouterr().out
    assert "vision" in out and "scripted" in out and "whole path" in out
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["states"] == 2 and set(report["vlms"]) == {"vision", "scripted"}
    # scripted answers each question's first answer: category 'bag' is wrong for a towel
    assert report["vlms"]["scripted"]["per_question"]["category"] == 0.0
    image = cv2.imread(str(tmp_path / "png" / "vision-category.png"))
    assert image is not None and image.shape[0] > 100


def test_unknown_backend_is_exit_2(saved, capsys):
    parser = argparse.ArgumentParser()
    eval_cli.add_arguments(parser)
    assert eval_cli.main(parser.parse_args(["--vlm", "visoin", "--data", str(saved)])) == 2
    assert "did you mean 'vision'?" in capsys.readouterr().out


def test_verb_is_registered():
    done = subprocess.run(
        [sys.executable, "-m", "tracer_bt", "eval-cot", "--help"], capture_output=True, text=True
    )
    assert done.returncode == 0 and "--vlm" in done.stdout
