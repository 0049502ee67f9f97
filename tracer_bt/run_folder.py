"""Run folders: created exclusively for one run, removed again when the run never started.

Two runs writing one folder tear each other's journal, and a reused folder silently mixes an
old run's images with a new run's journal. So a run folder is always *created* by the run that
uses it (``mkdir`` without ``exist_ok``: of two runs racing for one name, exactly one gets it)
and never reused; a run that fails before its first tick (a provider that cannot open, a full
disk) removes its folder again, so failed starts leave no empty run folders behind.
"""

from __future__ import annotations

import datetime
import shutil
from pathlib import Path

from tracer_bt.errors import TracerError

__all__ = ["RunFolderError", "create_run_dir", "discard_run_dir", "free_run_dir"]


class RunFolderError(TracerError):
    """The run folder cannot be created: it exists, a file is in the way, or the disk refuses."""


def _why(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def create_run_dir(given: Path | None, tree: str, base: Path | None = None) -> Path:
    """Create the run folder: ``given``, else ``runs/<tree>-<UTC timestamp>[-N]`` under ``base``.

    Args:
        given: the folder the user named (``--run-dir``); it must not exist yet.
        tree: the tree's name, for the default folder's name.
        base: where ``runs/`` goes (default: the cwd).

    Raises:
        RunFolderError: ``given`` exists (a folder: another run's; a file: in the way), or it
            cannot be created (no permission, a full disk, a file where a parent should be).
    """
    if given is not None:
        if given.exists():
            what = "a folder" if given.is_dir() else "a file, not a folder"
            raise RunFolderError(
                f"run folder {str(given)!r} already exists ({what}); a run folder holds one run: "
                "name a new one, or leave out --run-dir"
            )
        try:
            given.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:  # a file where a parent folder should be, no permission
            raise RunFolderError(f"cannot create run folder {str(given)!r}: {_why(exc)}") from exc
        try:
            given.mkdir()
        except FileExistsError as exc:  # created by another run between the check and now
            raise RunFolderError(
                f"run folder {str(given)!r} was just created by another run"
            ) from exc
        except OSError as exc:
            raise RunFolderError(f"cannot create run folder {str(given)!r}: {_why(exc)}") from exc
        return given
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y%m%d-%H%M%S")
    folder = (base or Path.cwd()) / "runs" / f"{tree}-{stamp}"
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunFolderError(f"cannot create {str(folder.parent)!r}: {_why(exc)}") from exc
    for n in range(1, 1000):
        candidate = folder if n == 1 else folder.with_name(f"{folder.name}-{n}")
        try:
            candidate.mkdir()
        except FileExistsError:
            continue
        except OSError as exc:
            raise RunFolderError(
                f"cannot create run folder {str(candidate)!r}: {_why(exc)}"
            ) from exc
        return candidate
    raise RunFolderError(f"999 run folders named {folder.name}-N exist already; clean up runs/")


def free_run_dir(folder: Path) -> Path:
    """``folder``, or ``folder-2``, ``folder-3``, ... : the first name not taken yet.

    For callers that choose run folders themselves (``tracer-bt bench`` into ``--out``); the run
    still creates the folder exclusively, so of two callers racing for a name one is refused.
    """
    candidate, n = folder, 1
    while candidate.exists():
        n += 1
        candidate = folder.with_name(f"{folder.name}-{n}")
    return candidate


def discard_run_dir(path: Path) -> None:
    """Remove a run folder whose run never ticked (best effort: it may hold nothing useful)."""
    shutil.rmtree(path, ignore_errors=True)
