"""The vision backend's network: a small CNN over the height map with one head per topic.

One forward pass answers every question about a frame: a shared trunk (three 3x3 conv +
max-pool stages over the 4 x 40 x 40 maps, the global scalars joined after) and a
linear head per topic whose classes are that topic's answers. About 30 k parameters: it
ships in the package (``perception/weights/vision_vlm.pt``, ~70 kB) and answers in about a
millisecond on a CPU core.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

__all__ = ["HEADS", "WEIGHTS", "build_net", "load_net"]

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


def build_net(n_scalars: int, heads: Mapping[str, tuple[str, ...]] = HEADS, channels: int = 4):
    """A fresh, untrained torch network: ``net(grid, scalars) -> {topic: logits}``."""
    import torch
    from torch import nn

    class Net(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.trunk = nn.Sequential(
                nn.Conv2d(channels, 8, 3, padding=1),
                nn.ReLU(),
                nn.MaxPool2d(2),
                nn.Conv2d(8, 16, 3, padding=1),
                nn.ReLU(),
                nn.MaxPool2d(2),
                nn.Conv2d(16, 16, 3, padding=1),
                nn.ReLU(),
                nn.MaxPool2d(2),
                nn.Flatten(),
            )
            self.joint = nn.Sequential(
                nn.Linear(16 * 5 * 5 + n_scalars, 64), nn.ReLU(), nn.Dropout(0.2)
            )
            self.heads = nn.ModuleDict({t: nn.Linear(64, len(c)) for t, c in heads.items()})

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
    net = build_net(int(saved["n_scalars"]), heads, int(saved.get("channels", 4)))
    net.load_state_dict(saved["state"])
    net.eval()
    return net, heads, dict(saved.get("meta", {}))
