"""One ``tracer-bt run``: load the tree, open the providers, run, write the run folder.

The order is chosen so that bad input fails before anything heavy starts: provider names are
checked first, the backend's module imported, then the tree is loaded and validated, then the
perception model and VLM the tree needs are imported (a tree with no ``ask`` never imports or
builds a VLM: ``tracer_bt.providers.needed``), and only then is the backend opened (a
simulator compiles its scene, a real robot connects). Whatever happens after that, the
journal is closed and the session is closed.

The run folder (``runs/<tree>-<YYYYmmdd-HHMMSS>`` under the cwd unless ``run_dir`` is given)
holds ``journal.jsonl``, ``before.png`` / ``after.png`` from ``session.snapshot`` and whatever
the backend writes (a video with ``video=True``).
"""

from __future__ import annotations

import dataclasses
import datetime
import secrets
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from tracer_bt.context import RunContext
from tracer_bt.halt import guarded
from tracer_bt.journal import Journal
from tracer_bt.providers import BACKENDS, PERCEPTION, VLMS, RunOptions, needed, no_provider
from tracer_bt.render.live import LiveDisplay
from tracer_bt.render.model import structure
from tracer_bt.runner import Runner, RunResult

__all__ = ["default_run_dir", "run_task"]


def default_run_dir(tree: str, base: Path | None = None) -> Path:
    """``runs/<tree>-<UTC timestamp>`` under ``base`` (the cwd), made unique with ``-2``, ..."""
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y%m%d-%H%M%S")
    folder = (base or Path.cwd()) / "runs" / f"{tree}-{stamp}"
    candidate, n = folder, 1
    while candidate.exists():
        n += 1
        candidate = folder.with_name(f"{folder.name}-{n}")
    return candidate


def _snapshot(session: Any, path: Path, journal: Journal) -> None:
    try:
        session.snapshot(path)
        journal.event("snapshot", path=path.name)
    except Exception as exc:  # an image is nice to have; never worth failing a run for
        journal.event("snapshot_failed", path=path.name, reason=f"{type(exc).__name__}: {exc}")


def _print_repeat_hint(
    tree: str, scene: Mapping[str, Any], options: RunOptions, out: TextIO
) -> None:
    """Say what was drawn (seed, texture, object) and the command line that repeats the run."""
    seed = scene.get("seed", options.seed)
    texture_name = scene.get("texture", options.texture)
    parts = [f"{tree}: seed {seed}"]
    if scene.get("object"):
        parts.append(f"object {scene['object']}")
    if texture_name:
        parts.append(f"texture {texture_name}")
    repeat = f"tracer-bt run {tree} --seed {seed}"
    if texture_name:
        repeat += f" --texture {texture_name}"
    print(", ".join(parts) + f"  (repeat: {repeat})", file=out, flush=True)


def run_task(
    tree: str,
    options: RunOptions | None = None,
    *,
    params: Mapping[str, Any] | None = None,
    stream: TextIO | None = None,
    live: bool = True,
    style: str = "ascii",
) -> RunResult:
    """Run a tree by name or path with the providers named in ``options``.

    Args:
        tree: an installed tree's name (``fold_hoodie``) or a YAML path.
        options: providers, seed, rate, timeout, run folder.
        params: the tree's ``params`` (as ``--param key=value`` gives them).
        stream: where the live status and the summary go (stdout).
        live: draw the status tree while it runs.
        style: ``ascii`` or ``unicode`` for the live drawing.

    Returns:
        The result, with ``run_dir`` set.

    Raises:
        ProviderError: an unknown provider or one whose module is missing.
        TreeLoadError: the tree file has errors.
    """
    from tracer_bt.loader import load_tree  # the loader pulls the skills in; keep it lazy

    options = dataclasses.replace(options) if options is not None else RunOptions()
    stream = stream if stream is not None else sys.stdout
    PERCEPTION.check(options.perception)
    VLMS.check(options.vlm)
    open_backend = BACKENDS.resolve(options.backend)
    loaded = load_tree(tree, params=dict(params or {}))
    uses = needed(loaded.root)
    make_perception = (
        PERCEPTION.resolve(options.perception) if "perception" in uses else no_provider
    )
    make_vlm = VLMS.resolve(options.vlm) if "vlm" in uses else no_provider
    if options.seed is None:
        options.seed = secrets.randbelow(2**31)
    run_dir = options.run_dir or default_run_dir(loaded.name)
    options.run_dir = run_dir
    run_dir.mkdir(parents=True, exist_ok=True)

    session = open_backend(loaded.task, options)
    _print_repeat_hint(loaded.name, session.describe(), options, stream)
    journal = Journal(run_dir / "journal.jsonl")
    try:
        context = RunContext(
            robot=session.robot,
            vlm=make_vlm(session),
            perception=make_perception(session),
            world=session.world,
            journal=journal,
            rng=np.random.default_rng(options.seed),
            extra=dict(options.extra),
            run_dir=run_dir,
        )
        nodes, _ = structure(loaded.root)
        journal.header(
            tree=loaded.name,
            description=loaded.description,
            files=[str(f) for f in loaded.files],
            task=loaded.task,
            params=dict(params or {}),
            options=options,
            seed=options.seed,
            session=session.describe(),
            structure=[n.to_dict() for n in nodes],
            blackboard=loaded.store.snapshot(),  # the defaults; later writes are records
            started=datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        )
        journal.flush()
        _snapshot(session, run_dir / "before.png", journal)
        display = LiveDisplay(stream, style=style, title=loaded.name) if live else None
        success = getattr(loaded.task, "success", None)
        world = session.world

        def measure() -> Any:
            return world.measure(success) if (world is not None and success) else None

        runner = Runner(
            loaded.root,
            context,
            options,
            name=loaded.name,
            measure=measure,
            display=(lambda w, c, t, s: display.update(w.view(), c, t, s)) if display else None,
            realtime=bool(getattr(session, "realtime", False)),
        )
        result = dataclasses.replace(runner.run(), run_dir=run_dir)
        # The run is over and the arms braked: what follows must not turn it into a traceback.
        late: list[str] = []
        if display is not None and runner.watch is not None:
            guarded(late, "display", display.final, runner.watch.view())
        _snapshot(session, run_dir / "after.png", journal)
        warnings = getattr(session.robot, "warnings", None)  # the backend's, e.g. EGM loss
        if callable(warnings):
            late.extend(guarded(late, "robot", warnings) or ())
        guarded(late, "journal", journal.write, {"type": "summary", **dataclasses.asdict(result)})
        _warn(late, stream)
        return result
    finally:
        closing: list[str] = []
        guarded(closing, "journal", journal.close)
        guarded(closing, "closing the backend", session.close)
        _warn(closing, stream)


def _warn(problems: list[str], stream: TextIO) -> None:
    """Say what failed after the run (a full disk, a backend that did not close)."""
    for problem in problems:
        try:
            print(f"warning: {problem}", file=stream, flush=True)
        except OSError:  # the terminal itself is gone: nothing left to tell
            pass
