"""The vision backend's network: a small CNN over the height map with one head per topic.

One forward pass answers every question about a frame: a shared trunk (three 3x3 conv +
max-pool stages over the 4-channel maps, 48 x 48 pooled to 6 x 6, the global scalars joined
after) and a linear head per topic whose classes are that topic's answers. The shipped size
(:data:`WIDTHS`, 8 / 16 / 32 channels and a joint layer of 96) has 122 k parameters: it ships
in the package (``perception/weights/vision_vlm.pt``, ~250 kB as float16) and answers in
about a millisecond on a CPU core. The original 8 / 16 / 16 / 64 (33 k) did not fit its own
training set (94.6 % of questions), the joint layer being the bottleneck; wider convolutions
cost ten times the training time.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from tracer_bt.perception.vlm.vision_features import GRID, VERSION

__all__ = ["HEADS", "WEIGHTS", "build_net", "choose", "load_net", "probabilities", "yes_threshold"]

_OBJECTS = (
    "bag",
    "cloth_hat",
    "cloth_sleeveless",
    "curtains",
    "dress",
    "hat",
    "long_T-shirt",
    "mask",
    "pants",
    "short_T-shirt",
    "shorts",
    "socks",
    "tie",
    "tissue",
    "towel",
)
_YES_NO = ("yes", "no")

#: Topic -> its classes (the answers the head chooses among), in the head's output order.
HEADS: dict[str, tuple[str, ...]] = {
    "category": _OBJECTS,
    "hood": _YES_NO,
    "sleeve": ("sleeveless", "short", "long", "none"),
    "leg": ("short", "long", "none"),
    **{
        t: _YES_NO
        for t in (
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
    },
}

WEIGHTS = Path(__file__).resolve().parents[1] / "weights" / "vision_vlm.pt"


#: Channels of the three conv stages and the joint layer's width (the shipped size).
WIDTHS = (8, 16, 32, 96)


def build_net(
    n_scalars: int,
    heads: Mapping[str, tuple[str, ...]] = HEADS,
    channels: int = 4,
    widths: tuple[int, int, int, int] = WIDTHS,
    grid: int = GRID,
):
    """A fresh, untrained torch network: ``net(grid, scalars) -> {topic: logits}``."""
    import torch
    from torch import nn

    c1, c2, c3, hidden = widths

    class Net(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.trunk = nn.Sequential(
                nn.Conv2d(channels, c1, 3, padding=1),
                nn.ReLU(),
                nn.MaxPool2d(2),
                nn.Conv2d(c1, c2, 3, padding=1),
                nn.ReLU(),
                nn.MaxPool2d(2),
                nn.Conv2d(c2, c3, 3, padding=1),
                nn.ReLU(),
                nn.MaxPool2d(2),
                nn.Flatten(),
            )
            self.joint = nn.Sequential(
                nn.Linear(c3 * (grid // 8) ** 2 + n_scalars, hidden), nn.ReLU(), nn.Dropout(0.2)
            )
            self.heads = nn.ModuleDict({t: nn.Linear(hidden, len(c)) for t, c in heads.items()})

        def forward(self, grid: torch.Tensor, scalars: torch.Tensor) -> dict[str, torch.Tensor]:
            z = self.joint(torch.cat([self.trunk(grid), scalars], dim=1))
            return {t: head(z) for t, head in self.heads.items()}

    return Net()


def load_net(path: Path | str = WEIGHTS):
    """(network in eval mode, its heads, its metadata) from a file that ``vision_train`` wrote.

    Raises:
        FileNotFoundError: no weights there (with the command that makes them).
    """
    import torch

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(
            f"vision VLM weights {path} are missing; make them with "
            "`python -m tracer_bt.perception.vlm.vision_train` (docs/vlm.md)"
        )
    saved = torch.load(path, map_location="cpu", weights_only=True)
    heads = {t: tuple(c) for t, c in saved["heads"].items()}
    version = int(saved.get("features", 2))
    if version != VERSION:
        raise FileNotFoundError(
            f"vision VLM weights {path} were trained on features version {version}, these are "
            f"version {VERSION}; make new ones with "
            "`python -m tracer_bt.perception.vlm.vision_train` (docs/vlm.md)"
        )
    widths = tuple(saved.get("widths", (8, 16, 16, 64)))  # files before widths were saved
    grid = int(saved.get("grid", 40))
    net = build_net(int(saved["n_scalars"]), heads, int(saved.get("channels", 4)), widths, grid)
    net.load_state_dict(saved["state"])
    net.eval()
    return net, heads, dict(saved.get("meta", {}))


def probabilities(net, grids, scalars) -> dict:
    """Topic -> class probabilities (N, classes) for a batch, the scene and its mirror averaged.

    Every object and every answer is symmetric left to right, so the mirrored height map
    (world y reversed) asks the same questions; averaging the two passes removes the
    network's own left-right bias (training mirrors at random) for a second ~0.5 ms pass.
    """
    import torch

    with torch.no_grad():
        grids = torch.as_tensor(grids)
        scalars = torch.as_tensor(scalars)
        both = net(torch.cat([grids, torch.flip(grids, dims=[3])]), torch.cat([scalars, scalars]))
    n = len(grids)
    return {t: torch.softmax(v, dim=1).reshape(2, n, -1).mean(0).numpy() for t, v in both.items()}


def choose(
    topic: str,
    probs: Mapping[str, float],
    allowed: Sequence[str],
    yes_thresholds: Mapping[str, float] | None = None,
    category: str | None = None,
) -> str:
    """The answer among ``allowed``: the most probable one, except that a yes / no topic with a
    threshold in ``yes_thresholds`` (the weights' ``meta["yes_thresholds"]``) answers "yes" only
    when P(yes) of the two reaches it. A key ``TOPIC:CATEGORY`` holds for that object only
    (``category``: what the tree concluded) and comes before a plain ``TOPIC``.

    Why a threshold: the two errors do not cost the same. A false "yes" on ``final_fold`` ends
    the task on a fold the measure then rejects; a false "no" costs one more fold, which the
    tree's feedback loop allows (docs/vlm.md has the figures the thresholds were chosen on).
    """
    threshold = yes_threshold(topic, allowed, yes_thresholds, category)
    if threshold is not None:
        p_yes = probs["yes"] / max(probs["yes"] + probs["no"], 1e-12)
        return "yes" if p_yes >= threshold else "no"
    return max(allowed, key=lambda a: probs[a])


def yes_threshold(
    topic: str,
    allowed: Sequence[str],
    yes_thresholds: Mapping[str, float] | None,
    category: str | None = None,
) -> float | None:
    """The P(yes) a "yes" needs for this yes / no question (``TOPIC:CATEGORY`` before
    ``TOPIC``), or None: not a yes / no question, or no threshold (the likelier answer wins).
    """
    if set(allowed) != {"yes", "no"}:
        return None
    table = yes_thresholds or {}
    return table.get(f"{topic}:{category}", table.get(topic))
