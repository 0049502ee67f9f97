"""The benchmarks' one way to report: the results as JSON, a short table, and a JSON file."""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any


def report(results: Mapping[str, Any], json_path: str | None, digits: int = 3) -> None:
    """Print ``results`` as JSON and their float figures as a table; write them to ``json_path``."""
    print(json.dumps(results, indent=1, default=float))
    for key, value in results.items():
        if isinstance(value, float):
            print(f"{key:28s} {value:10.{digits}f}")
    if json_path:
        with open(json_path, "w") as f:
            json.dump(results, f, indent=1, default=float)
