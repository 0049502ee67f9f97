"""Snapshots of task scenes as dataset frames; training on several dataset folders."""

import numpy as np
import pytest
from tracer_bt.perception.dataset import HELD_OUT_FAMILIES, load_manifest
from tracer_bt.perception.dataset_cli import parse_seeds
from tracer_bt.perception.snapshots import TRAIN_FAMILIES, record
from tracer_bt.perception.trainset import load_samples

from tracer_bt.vocabulary import AFFORDANCES


def test_parse_seeds_ranges_and_lists():
    assert parse_seeds("1-3,7") == [1, 2, 3, 7]
    assert parse_seeds("5") == [5]
    with pytest.raises(ValueError, match="--seeds 'a-3'"):
        parse_seeds("a-3")


def test_held_out_families_are_refused_for_training_and_only_they_for_testing(tmp_path):
    with pytest.raises(ValueError, match="'plaid' is held out"):
        record(tmp_path, "fold_towel", [1], ["solid", "plaid"], quiet=True)
    with pytest.raises(ValueError, match="'solid' is a training family"):
        record(tmp_path, "fold_towel", [1], ["solid"], split="test_texture", quiet=True)
    with pytest.raises(ValueError, match="split 'test'"):
        record(tmp_path, "fold_towel", [1], ["solid"], split="test", quiet=True)
    assert not list(tmp_path.iterdir())  # refused before anything is written


def test_train_families_are_the_worlds_less_the_held_out_ones():
    from tracer_bt.robots.world import TEXTURES

    assert set(TRAIN_FAMILIES) == set(TEXTURES) - set(HELD_OUT_FAMILIES)


@pytest.mark.slow
def test_towel_start_frames_hold_its_corners_and_train_with_the_random_scenes(tmp_path):
    """Two towel scenes (~3 s each): the far corners (pick) lie in the image's far half, the
    near ones (place) in its near half, and the folder loads beside another as one set.
    """
    manifest = record(tmp_path / "a", "fold_towel", [1], ["solid", "dots"], per_seed=2,
                      start_only=True, quiet=True)  # fmt: skip
    assert manifest["frames"] == 2 and not manifest["errors"]
    assert load_manifest(tmp_path / "a")["splits"] == {"train": 2}
    meta = manifest["frames_list"][0]
    assert meta["state"] == "start:fold_towel" and meta["family"] in ("solid", "dots")
    with np.load(tmp_path / "a" / meta["file"]) as z:
        rows = np.arange(224)[:, None]
        pick, place = z["heat_pick"].astype(float), z["heat_place"].astype(float)
        assert (pick * rows).sum() / pick.sum() < 100 < (place * rows).sum() / place.sum()
        assert z["cmask"].any() and meta["mask_iou"] > 0.9
    record(tmp_path / "b", "fold_towel", [2], ["noise"], start_only=True, quiet=True)
    both = load_samples([tmp_path / "a", tmp_path / "b"], ["train"], 32)
    assert len(both.meta) == 3 and both.gt.shape[1:] == (32, 32)
    assert AFFORDANCES.index("pick") in both.affordance


@pytest.mark.slow
def test_a_model_run_writes_its_frames_into_a_new_folder_and_one_sheet_per_call(tmp_path):
    """The diagnosis of a fold (``answer="model"``) called directly, into folders that do not
    exist yet (the first frame failed to write: the tree halted at its first skill): the towel's
    frame is recorded with its GT, and each call's sheet is RGB | GT | model side by side; the
    run's ``--set`` settings reach its VLM (``vlm_record``: the asked states, with their truths).
    """
    import cv2
    from tracer_bt.perception.snapshots import run_once
    from tracer_bt.perception.vlm.vision_data import load_states

    asks = {"vlm_record": str(tmp_path / "asks")}
    got = run_once(tmp_path / "new" / "frames", "fold_towel", 1, "solid", answer="model",
                   sheets=tmp_path / "sheets", extra=asks)  # fmt: skip
    assert got["metas"] and got["measure"] is not None
    meta = got["metas"][0]
    with np.load(tmp_path / "new" / "frames" / meta["file"]) as z:
        assert z["heat_pick"].max() > 0 and z["heat_place"].max() > 0
    sheets = sorted((tmp_path / "sheets").glob("towel_*.png"))
    assert len(sheets) >= 2  # pick and place at least
    assert cv2.imread(str(sheets[0])).shape[1] == 3 * 224
    states = load_states(tmp_path / "asks")
    assert states and all(truth["final_fold"] in ("yes", "no") for _, truth, _ in states)
