"""The measures of an object's state that trees check and tasks succeed by."""

__all__ = ["MEASURE_NAMES"]

#: Every measure a tree's ``task.success`` or a ``check`` may name.
MEASURE_NAMES: tuple[str, ...] = (
    "hood_folded",
    "sleeves_at_center",
    "cuffs_at_hem",
    "legs_folded",
    "final_fold",
    "tissue_pulled",
    "curtains_pulled",
    "lifted",
    "rolled",
)
