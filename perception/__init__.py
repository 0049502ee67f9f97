"""Perception: affordance heatmaps from camera frames, their metrics and the object mask.

``kld``, ``sim``, ``nss`` (the field's metrics), ``overflow``, ``fragmentation`` and
``zone_fragmentation`` (regions per GT zone) score a heatmap; ``object_mask`` finds the object
from RGB-D as a real robot would (table plane, minus the arms). Providers (``--perception
oracle`` / ``model``) are loaded by name.
"""

from tracer_bt.perception.metrics import (
    fragmentation,
    kld,
    metrics,
    nss,
    overflow,
    sim,
    zone_fragmentation,
)

__all__ = ["fragmentation", "kld", "metrics", "nss", "overflow", "sim", "zone_fragmentation"]
