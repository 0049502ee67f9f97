"""What a bench runs: one :class:`Episode` per task x texture x provider x episode number.

Seeds are derived, not counted: an episode's seed is a hash of (seed base, task, texture
family, episode number), so adding a task, a texture or a provider to a bench never changes
the scenes of the others, and every provider of one (task, texture, episode) sees the same
scene (their rows are paired). The seed is recorded with the episode, and
:func:`repeat_words` gives the ``tracer-bt run`` command line that repeats it alone.

The work list is episode-major (every cell's first episode, then every cell's second, ...):
bad input in any cell (an unknown texture) shows in the first wave of episodes, and a bench
stopped early has a few episodes of every cell rather than all of a few.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tracer_bt.vocabulary import object_spec

__all__ = [
    "DEFAULT_TASKS",
    "Episode",
    "Texture",
    "derive_seed",
    "object_for",
    "plan",
    "repeat_words",
    "texture_of",
    "thread_env",
]

#: Tasks benched when none are named, and the objects their episodes alternate between.
DEFAULT_TASKS: tuple[str, ...] = ("fold_towel", "fold_tshirt", "fold_hoodie")
_OBJECT_BY_EPISODE: dict[str, tuple[str, ...]] = {
    "fold_tshirt": tuple(object_spec(n).name for n in ("short_T-shirt", "long_T-shirt"))
}
#: Label of the texture column when no ``--texture`` is given (the backend draws one per seed).
DRAWN = "drawn"
#: Thread counts of the numeric libraries (OpenBLAS and torch read ``OMP_NUM_THREADS``): they
#: change the rounding of the physics and planning, so a fold's figures differ in the fourth
#: digit between 1 and 2 threads. Every episode runs with the same ones, whatever the executor.
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def thread_env(environ: Mapping[str, str] | None = None) -> dict[str, str]:
    """The thread settings episodes run with: the caller's, ``OMP_NUM_THREADS=1`` by default
    (one thread per worker: ``--workers`` processes share the cores).
    """
    environ = os.environ if environ is None else environ
    found = {name: environ[name] for name in THREAD_VARIABLES if name in environ}
    return {"OMP_NUM_THREADS": "1", **found}


_IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".gif", ".webp")


@dataclass(frozen=True)
class Texture:
    """A texture column: ``family`` labels it, ``value`` goes to ``--texture`` (``None``: drawn).

    A family name is its own label; an image file is labelled ``file:<stem>``.
    """

    family: str
    value: str | None


def texture_of(text: str) -> Texture:
    """The column of a ``--texture`` word: a family name, or an image file (a path)."""
    path = Path(text)
    if "/" in text or path.suffix.lower() in _IMAGE_SUFFIXES:
        return Texture(f"file:{path.stem}", text)
    return Texture(text, text)


@dataclass(frozen=True)
class Episode:
    """One run of the bench: what it runs and with which seed (picklable, for any executor).

    Attributes:
        index: position in the work list (results are put back in this order).
        task: the tree's name (the table's row).
        tree: the tree as given (a name or a YAML path).
        texture: the texture column.
        perception: affordance model name.
        vlm: VLM name.
        episode: episode number within its cell, 0-based.
        seed: the derived seed (:func:`derive_seed`).
        object: the object this episode folds (``None``: the tree's).
        backend: backend name.
        timeout_s: tree-time limit [s] (``None``: none).
        extra: ``--set`` settings (the object of a variant included).
        run_dir: the run folder this episode creates.
        env: the thread settings of the process that runs it (:func:`thread_env`).
    """

    index: int
    task: str
    tree: str
    texture: Texture
    perception: str
    vlm: str
    episode: int
    seed: int
    object: str | None
    backend: str = "mujoco"
    timeout_s: float | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)
    run_dir: str = ""
    env: Mapping[str, str] = field(default_factory=thread_env)

    @property
    def cell(self) -> tuple[str, str, str, str]:
        """``(task, texture family, perception, vlm)``: the table cell it counts in."""
        return (self.task, self.texture.family, self.perception, self.vlm)

    def options(self, run_dir: Path | None = None) -> Any:
        """The :class:`~tracer_bt.providers.RunOptions` of this episode."""
        from tracer_bt.providers import RunOptions

        return RunOptions(
            backend=self.backend,
            perception=self.perception,
            vlm=self.vlm,
            seed=self.seed,
            texture=self.texture.value,
            run_dir=run_dir,
            timeout_s=self.timeout_s,
            extra=dict(self.extra),
        )


def derive_seed(seed_base: int, task: str, texture: str, episode: int) -> int:
    """The seed of one episode: SHA-256 of its coordinates, folded into [0, 2**31).

    Stable across Python versions and machines (no ``hash()``), so a recorded table can be
    rerun cell by cell; providers are left out on purpose (paired rows).
    """
    key = f"tracer-bt bench|{seed_base}|{task}|{texture}|{episode}".encode()
    return int.from_bytes(hashlib.sha256(key).digest()[:8], "big") % 2**31


def object_for(task: str, episode: int) -> str | None:
    """The object episode ``episode`` of ``task`` uses (variants alternate), or ``None``."""
    variants = _OBJECT_BY_EPISODE.get(task)
    return variants[episode % len(variants)] if variants else None


def _folder_name(task: str, texture: Texture, perception: str, vlm: str, episode: int) -> str:
    family = texture.family.replace(":", "-").replace("/", "-")
    return f"{task}-{family}-{perception}-{vlm}-e{episode:03d}"


def plan(
    tasks: Sequence[tuple[str, str]],
    textures: Sequence[Texture],
    providers: Sequence[tuple[str, str]],
    episodes: int,
    *,
    seed_base: int = 0,
    backend: str = "mujoco",
    timeout_s: float | None = None,
    extra: Mapping[str, Any] | None = None,
    runs_dir: Path = Path("runs"),
    env: Mapping[str, str] | None = None,
) -> list[Episode]:
    """Every episode of a bench, episode-major.

    Args:
        tasks: ``(name, tree as given)`` per task.
        textures: the texture columns (one ``Texture(DRAWN, None)`` for the backend's own).
        providers: ``(perception, vlm)`` combinations.
        episodes: episodes per cell.
        seed_base: mixed into every seed (another base: other scenes).
        backend: backend name.
        timeout_s: tree-time limit per episode [s].
        extra: ``--set`` settings for every episode.
        runs_dir: where the episodes' run folders go.
        env: thread settings of the worker processes (default: :func:`thread_env`).
    """
    env = dict(thread_env() if env is None else env)
    work: list[Episode] = []
    for n in range(episodes):
        for task, tree in tasks:
            for texture in textures:
                seed = derive_seed(seed_base, task, texture.family, n)
                obj = object_for(task, n)
                settings = {**dict(extra or {}), **({"object": obj} if obj else {})}
                for perception, vlm in providers:
                    folder = _folder_name(task, texture, perception, vlm, n)
                    work.append(
                        Episode(len(work), task, tree, texture, perception, vlm, n, seed, obj,
                                backend, timeout_s, settings, str(runs_dir / folder), env)
                    )  # fmt: skip
    return work


def repeat_words(episode: Episode) -> list[str]:
    """The command line that repeats ``episode`` alone: its thread settings, then
    ``tracer-bt run`` (``OMP_NUM_THREADS=1 tracer-bt run fold_towel --seed ...``).
    """
    from tracer_bt.launch import repeat_command

    env = [f"{name}={value}" for name, value in sorted(episode.env.items())]
    words = env + repeat_command(episode.tree, episode.options())
    if episode.timeout_s is not None:
        words += ["--timeout", f"{episode.timeout_s:g}"]
    return words
