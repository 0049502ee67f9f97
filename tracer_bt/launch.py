"""One ``tracer-bt run``: load the tree, open the providers, run, write the run folder.

The order is chosen so that bad input fails before anything heavy starts: provider names are
checked first, the backend's module imported, then the tree is loaded and validated, then the
perception model and VLM the tree needs are imported (a tree with no ``ask`` never imports or
builds a VLM: ``tracer_bt.providers.needed``), and only then is the backend opened (a
simulator compiles its scene, a real robot connects). Whatever happens after that, the
journal is closed and the session is closed.

The run folder (``runs/<tree>-<YYYYmmdd-HHMMSS>`` under the cwd unless ``run_dir`` is given)
holds ``journal.jsonl``, ``before.png`` / ``after.png`` from ``session.snapshot`` and whatever
the backend writes (a video with ``video=True``). It is created for this run alone (never
reused: :mod:`tracer_bt.run_folder`) and removed again when the run fails before its first
tick. ``--set`` settings are checked against what the chosen providers declare
(:mod:`tracer_bt.run_settings`) before anything opens.
"""

from __future__ import annotations

import dataclasses
import datetime
import json
import logging
import secrets
import shlex
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from tracer_bt.context import RunContext
from tracer_bt.halt import guarded
from tracer_bt.inject import Injector, parse_faults
from tracer_bt.journal import Journal
from tracer_bt.providers import (
    BACKENDS,
    PERCEPTION,
    VLMS,
    ProviderError,
    RunOptions,
    needed,
    no_provider,
    refuse_none,
)
from tracer_bt.render.live import LiveDisplay
from tracer_bt.render.model import structure
from tracer_bt.render.progress import ActionProgress
from tracer_bt.run_folder import create_run_dir, discard_run_dir
from tracer_bt.run_settings import check_settings
from tracer_bt.runner import Runner, RunResult
from tracer_bt.terminal import printable

__all__ = ["repeat_command", "run_task"]

log = logging.getLogger(__name__)


def _preload(*factories: Any) -> None:
    """Import what providers list in ``PRELOAD`` before the backend opens.

    A real robot's EGM link is live once its backend opens, and a heavy first import there
    (torch holds the GIL for seconds) stalls the threads that feed the arms: the link faults.
    """
    import importlib

    for factory in factories:
        for module in getattr(factory, "PRELOAD", ()):
            importlib.import_module(module)


def _snapshot(session: Any, path: Path, journal: Journal) -> None:
    try:
        session.snapshot(path)
        journal.event("snapshot", path=path.name)
    except Exception as exc:  # an image is nice to have; never worth failing a run for
        journal.event("snapshot_failed", path=path.name, reason=f"{type(exc).__name__}: {exc}")


def _check_measure(task: Any, world: Any, backend: str) -> None:
    """Refuse before the first tick a success measure the backend's world cannot compute."""
    success = getattr(task, "success", None)
    if not success or world is None or not callable(getattr(world, "measures", None)):
        return
    available = tuple(world.measures())
    if success not in available:
        raise ProviderError(
            f"backend {backend!r} cannot measure {success!r} (the tree's task.success); "
            f"its world measures: {', '.join(available) or 'nothing'} "
            "(use --backend mujoco for the simulated measures)"
        )


def _dotted(values: Mapping[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """``{"a": {"b": 1}} -> [("a.b", 1)]``: nested settings back as ``--set`` writes them."""
    out: list[tuple[str, Any]] = []
    for key, value in values.items():
        if isinstance(value, Mapping) and value:
            out.extend(_dotted(value, f"{prefix}{key}."))
        else:
            out.append((f"{prefix}{key}", value))
    return out


def _print_repeat_hint(
    name: str,
    tree: str,
    task: Any,
    scene: Mapping[str, Any],
    options: RunOptions,
    params: Mapping[str, Any] | None,
    out: TextIO,
) -> None:
    """Say what was drawn (seed, texture, object) and the command line that repeats the run.

    The command names the tree as it was given (a YAML path stays a path), the providers that
    are not the defaults, and the params; a tree with no ``task`` names no object.
    """
    seed = scene.get("seed", options.seed)
    texture_name = scene.get("texture", options.texture)
    parts = [f"{printable(name)}: seed {seed}"]
    if getattr(task, "object", None) and scene.get("object"):
        parts.append(f"object {printable(scene['object'])}")
    if texture_name:
        parts.append(f"texture {printable(texture_name)}")
    words = repeat_command(tree, dataclasses.replace(options, seed=seed), texture_name, params)
    repeat = printable(shlex.join(words))
    print(", ".join(parts) + f"  (repeat: {repeat})", file=out, flush=True)


def repeat_command(
    tree: str,
    options: RunOptions,
    texture: str | None = None,
    params: Mapping[str, Any] | None = None,
) -> list[str]:
    """The ``tracer-bt run`` words that repeat a run: the tree as given, ``--seed``, the providers
    that are not the defaults, the texture, the params and the ``--set`` settings.

    ``texture`` is what the backend drew or was given (``options.texture`` when ``None``).
    """
    words = ["tracer-bt", "run", tree, "--seed", str(options.seed)]
    defaults = RunOptions()
    for flag in ("backend", "perception", "vlm"):
        if getattr(options, flag) != getattr(defaults, flag):
            words += [f"--{flag}", str(getattr(options, flag))]
    texture = texture or options.texture
    if texture:
        words += ["--texture", str(texture)]
    for flag, values in (("--param", params or {}), ("--set", options.extra)):
        for key, value in _dotted(values):
            words += [flag, f"{key}={value if isinstance(value, str) else json.dumps(value)}"]
    return words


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
        live: draw the status tree while it runs (else: a line per action started and
            finished, with its elapsed time).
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
    faults = parse_faults(options.inject) + loaded.faults  # bad specs fail before anything opens
    uses = needed(loaded.root)
    refuse_none(loaded.root, loaded.name, {"vlm": options.vlm, "perception": options.perception})
    make_perception = (
        PERCEPTION.resolve(options.perception) if "perception" in uses else no_provider
    )
    make_vlm = VLMS.resolve(options.vlm) if "vlm" in uses else no_provider
    chosen = [(f"backend {options.backend!r}", open_backend)]  # a provider never built reads none
    chosen += [(f"VLM {options.vlm!r}", make_vlm)] if "vlm" in uses else []
    chosen += (
        [(f"perception {options.perception!r}", make_perception)] if "perception" in uses else []
    )
    options.extra = check_settings(options.extra, chosen)
    if options.seed is None:
        options.seed = secrets.randbelow(2**31)
    run_dir = create_run_dir(options.run_dir, loaded.name)  # exclusively: one run, one folder
    options.run_dir = run_dir
    log.info("run folder %s", run_dir)
    session = None
    try:
        _preload(make_perception, make_vlm)
        log.info("opening backend %r (seed %s)", options.backend, options.seed)
        opened = time.perf_counter()
        session = open_backend(loaded.task, options)
        log.info("backend %r open in %.2f s", options.backend, time.perf_counter() - opened)
        _check_measure(loaded.task, session.world, options.backend)
        hint_of = (loaded.name, tree, loaded.task)
        _print_repeat_hint(*hint_of, session.describe(), options, params, stream)
        journal = Journal(run_dir / "journal.jsonl")
    except BaseException:
        if session is not None:
            guarded([], "closing the backend", session.close)
        discard_run_dir(run_dir)  # a failed start leaves no empty run folder
        log.info("removed run folder %s: the run failed before its first tick", run_dir)
        raise
    ticked = False
    try:
        injector = Injector(faults, journal, seed=options.seed)
        context = RunContext(
            robot=injector.wrap_robot(session.robot),
            vlm=injector.wrap_vlm(make_vlm(session)),
            perception=injector.wrap_perception(make_perception(session)),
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
            # the defaults; later writes are records (a loaded tree always has its store)
            blackboard=loaded.store.snapshot() if loaded.store is not None else {},
            started=datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        )
        journal.flush()
        _snapshot(session, run_dir / "before.png", journal)
        # quiet: no tree, but a line per action started and finished (a fold takes minutes)
        display: LiveDisplay | ActionProgress = (
            LiveDisplay(stream, style=style, title=loaded.name) if live else ActionProgress(stream)
        )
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
        ticked = True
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
        if not ticked:  # failed before the first tick (the header on a full disk, a provider)
            discard_run_dir(run_dir)
        _warn(closing, stream)


def _warn(problems: list[str], stream: TextIO) -> None:
    """Say what failed after the run (a full disk, a backend that did not close)."""
    for problem in problems:
        try:
            print(f"warning: {printable(problem)}", file=stream, flush=True)
        except OSError:  # the terminal itself is gone: nothing left to tell
            pass
