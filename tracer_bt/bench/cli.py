"""``tracer-bt bench``: success rates per task x texture family x providers, in simulation.

Example::

    tracer-bt bench fold_hoodie --episodes 10 --texture solid stripes plaid dots print
    tracer-bt bench fold_towel --episodes 4 --vlm oracle vision --workers 2 --out runs/vlm
    tracer-bt bench fold_towel --executor ray --address 10.0.0.5:6379 --workers 32

Writes ``bench.json`` (how it was run, the table, times, every episode), ``bench.md`` and
``bench.png`` into ``--out`` with a run folder per episode below it, and prints the table.
Exit 0 when every row (task x providers over its textures) meets ``--bar``, 1 otherwise,
2 on bad input, 130 when interrupted (the episodes finished by then are written).
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import itertools
import json
import os
import shlex
import signal
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from tracer_bt.bench.executors import EXECUTORS, BenchInputError, check_executor, execute
from tracer_bt.bench.harness import EpisodeResult
from tracer_bt.bench.plan import DEFAULT_TASKS, DRAWN, Texture, plan, texture_of
from tracer_bt.bench.progress import Progress, duration
from tracer_bt.bench.table import markdown, success_table, to_json
from tracer_bt.cli.argtypes import finite_non_negative, finite_positive, positive_int, seed
from tracer_bt.cli.parser import _key_value, nest_settings
from tracer_bt.result import EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_OK
from tracer_bt.terminal import printable

__all__ = ["EXAMPLES", "HELP", "add_arguments", "main"]

HELP = "success rates per task x texture x providers, in simulation"
EXAMPLES = """examples:
  tracer-bt bench                                        the three folds, 10 episodes each
  tracer-bt bench fold_hoodie --episodes 10 --texture solid stripes plaid dots print
  tracer-bt bench fold_towel --texture plaid my_cloth.png --vlm oracle vision --workers 2
  tracer-bt bench fold_towel --executor ray --address 10.0.0.5:6379 --workers 32
repeat one episode: the command printed for a failed one, or bench.json's "repeat"."""


def _rate(text: str) -> float:
    """A success rate in [0, 1]."""
    value = finite_non_negative(text)
    if value > 1:
        raise argparse.ArgumentTypeError(f"a success rate is in 0..1 (0.9 = 90 %), got {text!r}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The bench's options."""
    parser.add_argument("trees", nargs="*", default=list(DEFAULT_TASKS), metavar="TREE",
                        help="installed tree names or YAML paths")  # fmt: skip
    parser.add_argument("--episodes", type=positive_int, default=10, help="episodes per cell")
    parser.add_argument("--texture", nargs="+", default=[], metavar="FAMILY|FILE",
                        help="texture families or image files, a column each "
                        "(default: the backend draws one per seed)")  # fmt: skip
    parser.add_argument("--perception", nargs="+", default=["oracle"], metavar="NAME",
                        help="affordance models (every one with every --vlm)")  # fmt: skip
    parser.add_argument("--vlm", nargs="+", default=["oracle"], metavar="NAME", help="VLMs")
    parser.add_argument("--backend", default="mujoco", help="robot backend")
    parser.add_argument("--workers", "--jobs", type=positive_int, default=1,
                        help="episodes at a time")  # fmt: skip
    parser.add_argument("--executor", choices=EXECUTORS, default="process",
                        help="process: a local process pool; ray: Ray")  # fmt: skip
    parser.add_argument("--address", help="Ray cluster address (default: a local Ray instance)")
    parser.add_argument("--seed-base", type=seed, default=0, help="mixed into every seed")
    parser.add_argument("--timeout", type=finite_positive, default=240.0,
                        help="tree-time limit per episode [s]")  # fmt: skip
    parser.add_argument("--bar", type=_rate, default=0.9,
                        help="success rate every row must reach")  # fmt: skip
    parser.add_argument("--set", action="append", type=_key_value, default=[], metavar="K=V",
                        help="backend/provider setting for every episode (repeatable)")  # fmt: skip
    parser.add_argument("--out", type=Path, help="output folder (default: runs/bench-<time>)")


def _tasks(trees: list[str]) -> list[tuple[str, str]]:
    """``(name, tree to run)`` per tree, each loaded once here: errors before any episode."""
    from tracer_bt.loader import load_tree

    out: dict[str, str] = {}
    for tree in trees:
        name = load_tree(tree).name
        if name in out:
            raise BenchInputError(f"two trees named {name!r}: {out[name]!r} and {tree!r}")
        path = Path(tree)  # a path runs from any worker's folder; a name stays a name
        out[name] = str(path.resolve()) if path.suffix in (".yaml", ".yml") else tree
    return list(out.items())


def _textures(words: list[str]) -> list[Texture]:
    """The texture columns; image files must exist, and run by absolute path from any worker."""
    if not words:
        return [Texture(DRAWN, None)]
    textures = []
    for word in words:
        texture = texture_of(word)
        if texture.family.startswith("file:"):
            if not Path(word).is_file():
                raise BenchInputError(f"texture file {word!r} not found")
            texture = Texture(texture.family, str(Path(word).resolve()))
        textures.append(texture)
    families = [t.family for t in textures]
    twice = sorted({f for f in families if families.count(f) > 1})
    if twice:
        raise BenchInputError(f"texture column named twice: {', '.join(twice)}")
    return textures


def _check_providers(args: argparse.Namespace) -> None:
    from tracer_bt.providers import BACKENDS, PERCEPTION, VLMS

    BACKENDS.check(args.backend)
    for name in args.perception:
        PERCEPTION.check(name)
    for name in args.vlm:
        VLMS.check(name)


def _out_dir(given: Path | None) -> Path:
    from tracer_bt.run_folder import free_run_dir

    if given is None:
        stamp = datetime.datetime.now(datetime.UTC).strftime("%Y%m%d-%H%M%S")
        return free_run_dir(Path("runs") / f"bench-{stamp}")
    if (given / "bench.json").exists():  # never overwrite an earlier bench's table
        free = free_run_dir(given)
        print(f"{given} holds an earlier bench: writing to {free}")
        return free
    return given


def _write(out: Path, results: list[EpisodeResult], bench: dict[str, Any], bar: float) -> str:
    """Write bench.json, bench.md and bench.png; return the Markdown."""
    table = success_table(results, bar)
    (out / "bench.json").write_text(to_json(table, results, bench), encoding="utf-8")
    text = markdown(table, results, title="Success table" + ("" if bench["complete"]
                                                             else " (incomplete)"))  # fmt: skip
    (out / "bench.md").write_text(text, encoding="utf-8")
    try:
        from tracer_bt.bench.plot import plot_success

        plot_success(table, out / "bench.png")
    except ImportError:
        print("no bench.png: OpenCV is missing (pip install 'tracer-bt[sim]')", file=sys.stderr)
    return text


def _repeat(args: argparse.Namespace, tasks: list[tuple[str, str]], textures: list[Texture]) -> str:
    """The ``tracer-bt bench`` command line that runs this bench's episodes again."""
    words = ["tracer-bt", "bench", *(tree for _, tree in tasks), "--episodes", str(args.episodes)]
    if textures[0].value is not None:
        words += ["--texture", *(t.value or "" for t in textures)]
    words += ["--perception", *args.perception, "--vlm", *args.vlm, "--backend", args.backend,
              "--seed-base", str(args.seed_base), "--timeout", f"{args.timeout:g}"]  # fmt: skip
    for key, value in args.set:
        words += ["--set", f"{key}={value if isinstance(value, str) else json.dumps(value)}"]
    return shlex.join(words)


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Ignore SIGINT and SIGTERM (main thread only) while the results are written."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held = {sig: signal.signal(sig, signal.SIG_IGN) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in held.items():
            signal.signal(sig, handler)


def main(args: argparse.Namespace) -> int:
    """Run the bench; exit 0 when every row meets the bar, 1 otherwise (130: interrupted)."""
    check_executor(args.executor, args.address)
    _check_providers(args)
    textures = _textures(args.texture)
    tasks = _tasks(args.trees)
    out = _out_dir(args.out)
    (out / "episodes").mkdir(parents=True, exist_ok=True)
    providers = list(itertools.product(args.perception, args.vlm))
    work = plan(tasks, textures, providers, args.episodes, seed_base=args.seed_base,
                backend=args.backend, timeout_s=args.timeout, extra=nest_settings(args.set),
                runs_dir=(out / "episodes").resolve())  # fmt: skip
    bench = {
        "trees": [tree for _, tree in tasks], "textures": [t.family for t in textures],
        "texture_values": [t.value for t in textures], "perception": args.perception,
        "vlm": args.vlm, "backend": args.backend, "episodes": args.episodes,
        "seed_base": args.seed_base, "timeout_s": args.timeout, "settings": nest_settings(args.set),
        "executor": args.executor, "address": args.address, "workers": args.workers,
        "cpus": os.cpu_count(),
        "started": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "repeat": _repeat(args, tasks, textures),
    }  # fmt: skip
    print(f"bench: {len(work)} episodes ({len(tasks)} task(s) x {len(textures)} texture(s) x "
          f"{len(providers)} provider set(s) x {args.episodes}), {args.workers} at a time "
          f"({args.executor}); output {out}", flush=True)  # fmt: skip
    results: list[EpisodeResult] = []
    halted: list[EpisodeResult] = []
    progress = Progress(len(work))

    def done(result: EpisodeResult) -> None:
        # An episode the bench's own stop halted says nothing about success: kept out of the
        # table (its run folder stays), however the stop and its result raced each other.
        if result.outcome == "interrupted":
            halted.append(result)
            return
        results.append(result)
        progress(result)

    start = time.monotonic()
    code = None
    try:
        execute(work, executor=args.executor, workers=args.workers, address=args.address,
                on_done=done)  # fmt: skip
    except KeyboardInterrupt:
        code = EXIT_INTERRUPTED
    except BaseException:  # bad input met late, a dead worker: keep what finished, then say it
        progress.close()
        if results:
            bench.update(wall_s=round(time.monotonic() - start, 1), complete=False)
            _write(out, results, bench, args.bar)
        raise
    progress.close()
    complete = code is None and not halted
    bench.update(wall_s=round(time.monotonic() - start, 1), complete=complete, halted=len(halted))
    if not results:
        return code or EXIT_FAILURE
    with _signals_held():  # a second Ctrl-C / SIGTERM must not lose the episodes that finished
        text = _write(out, results, bench, args.bar)
    shown = text.split("\n## Failed episodes")[0].split("\n## Times")[0].rstrip()
    print("\n".join(printable(line) for line in shown.splitlines()))
    print(f"\n{len(results)}/{len(work)} episodes in {duration(bench['wall_s'])}; "
          f"{out / 'bench.json'}, {out / 'bench.md'}, {out / 'bench.png'}")  # fmt: skip
    if code is not None:
        return code
    table = success_table(results, args.bar)
    return EXIT_OK if all(row["meets_bar"] for row in table["rows"]) else EXIT_FAILURE
