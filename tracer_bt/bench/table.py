"""The success table of a bench: cells, rows, their Markdown, and the JSON of it all.

A cell is one (task, texture family, perception, vlm): its episodes, passes, success rate and
the 95 % Wilson interval of that rate (with 10 episodes a 90 % cell is 60-98 %: the interval
says how far to trust a difference between cells). A row is one (task, perception, vlm) over
all its textures; ``--bar`` is judged on rows.

The table holds outcomes only, so two executors' tables of the same seeds compare equal;
times are in :func:`timing`.
"""

from __future__ import annotations

import json
import math
import statistics
from collections.abc import Sequence
from dataclasses import asdict
from typing import Any

from tracer_bt.bench.harness import EpisodeResult

__all__ = ["markdown", "success_table", "timing", "to_json", "wilson"]


def wilson(passed: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of ``passed / n`` (95 % by default); ``(0, 1)`` when n = 0."""
    if n == 0:
        return (0.0, 1.0)
    p = passed / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (round(max(0.0, centre - half), 4), round(min(1.0, centre + half), 4))


def _group(results: Sequence[EpisodeResult], key: Any) -> dict[Any, list[EpisodeResult]]:
    groups: dict[Any, list[EpisodeResult]] = {}
    for r in sorted(results, key=lambda r: r.index):
        groups.setdefault(key(r), []).append(r)
    return groups


def _counts(rs: Sequence[EpisodeResult]) -> dict[str, Any]:
    passed = sum(r.passed for r in rs)
    low, high = wilson(passed, len(rs))
    return {
        "episodes": len(rs),
        "passed": passed,
        "success_rate": round(passed / len(rs), 4),
        "ci95": [low, high],
        "failed": [{"episode": r.episode, "seed": r.seed} for r in rs if not r.passed],
    }


def success_table(results: Sequence[EpisodeResult], bar: float = 0.9) -> dict[str, Any]:
    """``{"textures": [...], "cells": [...], "rows": [...]}``, in work order.

    Each row says whether its success rate meets ``bar``.
    """
    textures = list(dict.fromkeys(r.texture for r in sorted(results, key=lambda r: r.index)))
    cells = [
        {"task": t, "texture": x, "perception": p, "vlm": v, **_counts(rs)}
        for (t, x, p, v), rs in _group(results, lambda r: r.cell).items()
    ]
    rows = []
    for (t, p, v), rs in _group(results, lambda r: (r.task, r.perception, r.vlm)).items():
        counts = _counts(rs)
        rows.append({"task": t, "perception": p, "vlm": v, **counts,
                     "meets_bar": counts["success_rate"] >= bar})  # fmt: skip
    return {"bar": bar, "textures": textures, "cells": cells, "rows": rows}


def timing(results: Sequence[EpisodeResult]) -> list[dict[str, Any]]:
    """Per row: mean and max episode wall time, mean simulated time, sim / wall [s]."""
    out = []
    for (t, p, v), rs in _group(results, lambda r: (r.task, r.perception, r.vlm)).items():
        wall = statistics.fmean(r.episode_wall_s for r in rs)
        sim = statistics.fmean(r.sim_time_s for r in rs)
        out.append({
            "task": t, "perception": p, "vlm": v,
            "episode_wall_s_mean": round(wall, 2),
            "episode_wall_s_max": round(max(r.episode_wall_s for r in rs), 2),
            "sim_s_mean": round(sim, 2),
            "sim_per_wall": round(sim / wall, 3) if wall > 0 else None,
        })  # fmt: skip
    return out


def _pct(counts: dict[str, Any]) -> str:
    return f"{counts['passed']}/{counts['episodes']} ({100 * counts['success_rate']:.0f} %)"


def markdown(
    table: dict[str, Any], results: Sequence[EpisodeResult], title: str = "Success table"
) -> str:
    """The table as Markdown: a row per task x providers, a column per texture family, the
    failed episodes with the command that repeats each, and the times.
    """
    by_cell = {(c["task"], c["texture"], c["perception"], c["vlm"]): c for c in table["cells"]}
    head = ["task", "perception", "vlm", *table["textures"], "all", f"bar {table['bar']:.0%}"]
    lines = [f"# {title}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in table["rows"]:
        key = (row["task"], row["perception"], row["vlm"])
        cols = [_pct(c) if (c := by_cell.get((key[0], x, *key[1:]))) else "-"
                for x in table["textures"]]  # fmt: skip
        verdict = "ok" if row["meets_bar"] else "**below**"
        lines.append("| " + " | ".join([*key, *cols, f"**{_pct(row)}**", verdict]) + " |")
    lines += ["", "Cells: passed/episodes (success rate); 95 % Wilson intervals in bench.json."]
    failed = [r for r in sorted(results, key=lambda r: r.index) if not r.passed]
    if failed:
        lines += ["", "## Failed episodes", ""]
        for r in failed:
            reason = (r.reason or r.outcome).replace("|", "\\|").replace("\n", " ")
            lines.append(f"- {r.task} / {r.texture} / {r.perception}+{r.vlm} episode {r.episode} "
                         f"(seed {r.seed}): {reason}  \n  `{r.repeat}`")  # fmt: skip
    lines += ["", "## Times", "", "| task | perception | vlm | wall s (mean) | wall s (max) | "
              "sim s (mean) | sim / wall |", "|---|---|---|---|---|---|---|"]  # fmt: skip
    for t in timing(results):
        lines.append(f"| {t['task']} | {t['perception']} | {t['vlm']} | "
                     f"{t['episode_wall_s_mean']:.1f} | {t['episode_wall_s_max']:.1f} | "
                     f"{t['sim_s_mean']:.1f} | {t['sim_per_wall']} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def to_json(table: dict[str, Any], results: Sequence[EpisodeResult], bench: dict[str, Any]) -> str:
    """The bench's JSON: how it was run (``bench``), the ``table``, ``timing``, ``episodes``."""
    episodes = [asdict(r) for r in sorted(results, key=lambda r: r.index)]
    return json.dumps(
        {"bench": bench, "table": table, "timing": timing(results), "episodes": episodes},
        indent=2,
    )
