"""The ablation's scoring: regions beyond the GT's own, by hand on blob maps."""

import numpy as np
from tracer_bt.perception.evaluate import evaluate
from tracer_bt.perception.trainset import Samples


def _blobs(centres, size=224, r=12):
    yy, xx = np.mgrid[0:size, 0:size]
    out = np.zeros((size, size), np.float32)
    for y, x in centres:
        out[(yy - y) ** 2 + (xx - x) ** 2 <= r * r] = 1.0
    return out


def test_extra_regions_count_only_regions_beyond_the_gts():
    two = _blobs([(60, 60), (60, 160)])  # a pair: two corners
    gt = (255 * two).astype(np.uint8)[None]
    s = Samples(
        rgb=np.zeros((1, 64, 64, 3), np.uint8), cmask=np.ones((1, 64, 64), np.uint8),
        frame=np.array([0]), affordance=np.array([0]), obj=np.array([0]),
        gt=np.zeros((1, 64, 64), np.float32), gt224=gt, gt_mask=np.ones((1, 224, 224), np.uint8),
        meta=[{"family": "solid"}],
    )  # fmt: skip
    maps = {
        "one": _blobs([(60, 60)]),
        "same two": two,
        "three": _blobs([(60, 60), (60, 160), (170, 110)]),
    }
    runs = {k: (lambda s, idx, m=m: m[None]) for k, m in maps.items()}
    res = evaluate(s, runs)
    frag = {k: res[k]["mean"]["fragmentation"] for k in maps}
    extra = {k: res[k]["mean"]["extra_regions"] for k in maps}
    assert frag == {"one": 1.0, "same two": 2.0, "three": 3.0}
    assert extra == {"one": 0.0, "same two": 0.0, "three": 1.0}
    assert res["one"]["gt_fragmentation"] == 2.0
    zone = {k: res[k]["mean"]["zone_fragmentation"] for k in maps}
    assert zone == {"one": 1.0, "same two": 1.0, "three": 1.5}  # the third joins a zone
