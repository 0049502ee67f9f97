"""The run journal: one JSON object per line, flushed every tick.

A failed fold must be explainable afterwards, so everything a run decided goes here: a header
(tree, files, options, seed, the session's ``describe()``, the tree's structure), then per tick
every status change (node path, old, new, TA-CoT label), blackboard writes, gate decisions,
leaf outcomes with their reasons, and the events skills record through ``context.record``.
The journal alone is enough for ``tracer-bt replay``.

Records (``type`` field): ``header``, ``status``, ``label``, ``blackboard``, ``outcome``,
``event``, ``halt``, ``summary``. Every record after the header carries ``tick`` (0-based) and
``t`` (tree time [s]). Values are made JSON-safe by :func:`to_jsonable`: numpy arrays of up to
``inline_limit`` elements become lists; larger ones are saved as ``.npy`` files in
``arrays/`` beside the journal and replaced by a summary that names the file.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import threading
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np

from tracer_bt.errors import TracerError

__all__ = ["Journal", "JournalError", "read_journal", "to_jsonable"]

FORMAT = 1


class JournalError(TracerError):
    """A journal file that is missing, empty, not a tracer-bt journal, or already there."""


class _ArraySink:
    """Saves big arrays as .npy files in a folder (created on first use)."""

    def __init__(self, folder: Path | None):
        self.folder = folder
        self.count = 0

    def save(self, array: np.ndarray, hint: str) -> str | None:
        if self.folder is None:
            return None
        self.folder.mkdir(parents=True, exist_ok=True)
        self.count += 1
        safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in hint)[:40] or "array"
        name = f"{self.count:05d}_{safe}.npy"
        np.save(self.folder / name, array)
        return f"{self.folder.name}/{name}"


def _array(value: np.ndarray, inline_limit: int, sink: _ArraySink | None, hint: str) -> Any:
    if value.size <= inline_limit and value.dtype.kind in "biufcU?":
        return to_jsonable(value.tolist())
    summary: dict[str, Any] = {
        "__ndarray__": True,
        "shape": list(value.shape),
        "dtype": str(value.dtype),
    }
    if value.dtype.kind in "biuf" and value.size:
        finite = value[np.isfinite(value)] if value.dtype.kind == "f" else value
        if finite.size:
            summary.update(
                min=float(finite.min()), max=float(finite.max()), mean=float(finite.mean())
            )
    saved = sink.save(value, hint) if sink is not None else None
    if saved:
        summary["file"] = saved
    return summary


def to_jsonable(
    value: Any, *, inline_limit: int = 64, sink: _ArraySink | None = None, hint: str = ""
) -> Any:
    """Turn ``value`` into something ``json.dumps`` accepts, losslessly where it is small.

    numpy scalars -> Python numbers; arrays -> lists (small) or a summary (+ .npy file when a
    sink is given); dataclasses (Pose, Measure, VLMAnswer...) -> dicts, or their ``to_dict()``;
    enums -> their name; paths -> str; sets/tuples -> lists; NaN/inf -> strings ``"nan"``,
    ``"inf"``; anything else -> ``repr``.
    """

    def rec(v: Any, h: str = hint) -> Any:
        return to_jsonable(v, inline_limit=inline_limit, sink=sink, hint=h)

    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    if isinstance(value, np.generic):
        return rec(value.item())
    if isinstance(value, np.ndarray):
        return _array(value, inline_limit, sink, hint)
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, "to_dict") and callable(value.to_dict):
        return rec(value.to_dict())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: rec(getattr(value, f.name), f.name) for f in dataclasses.fields(value)}
    if isinstance(value, Mapping):
        return {str(k): rec(v, str(k)) for k, v in value.items()}
    if isinstance(value, list | tuple | set | frozenset):
        items = sorted(value, key=repr) if isinstance(value, set | frozenset) else value
        return [rec(v) for v in items]
    return repr(value)


class Journal:
    """Appends records to ``path`` (JSON lines); thread-safe; flushed by :meth:`flush`.

    Args:
        path: the journal file (its folder is created).
        inline_limit: arrays with more elements are saved beside the journal, not inlined.
    """

    def __init__(self, path: str | Path, *, inline_limit: int = 64):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:  # created, never reused: two runs must not write (or overwrite) one journal
            self._file: IO[str] | None = self.path.open("x", encoding="utf-8")
        except FileExistsError as exc:
            raise JournalError(
                f"{self.path} already exists: a journal holds one run (choose a new run folder)"
            ) from exc
        self._lock = threading.Lock()
        self._sink = _ArraySink(self.path.parent / "arrays")
        self.inline_limit = inline_limit
        self.tick = 0
        self.time_s = 0.0
        self.records = 0

    def write(self, record: Mapping[str, Any]) -> None:
        """Append one record (made JSON-safe); records after the header get tick and time."""
        with self._lock:
            if self._file is None:
                return  # closed: late events from worker threads are dropped, not raised
            data = dict(record)
            if data.get("type") != "header":
                data.setdefault("tick", self.tick)
                data.setdefault("t", round(self.time_s, 6))
            safe = to_jsonable(
                data, inline_limit=self.inline_limit, sink=self._sink, hint=str(data.get("key", ""))
            )
            self._file.write(json.dumps(safe, separators=(",", ":")) + "\n")
            self.records += 1

    def header(self, **fields: Any) -> None:
        """Write the header record (call once, first)."""
        self.write({"type": "header", "format": FORMAT, **fields})

    def event(self, event: str, **data: Any) -> None:
        """A skill's or node's own event (what ``RunContext.record`` writes)."""
        self.write({"type": "event", "event": event, **data})

    def set_tick(self, tick: int, time_s: float) -> None:
        """Stamp following records with this tick and tree time [s]."""
        with self._lock:
            self.tick = tick
            self.time_s = time_s

    def flush(self) -> None:
        with self._lock:
            if self._file is not None:
                self._file.flush()

    def close(self) -> None:
        with self._lock:
            if self._file is not None:
                self._file.flush()
                self._file.close()
                self._file = None

    @property
    def closed(self) -> bool:
        return self._file is None

    def __enter__(self) -> Journal:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _record_problem(record: Any) -> str | None:
    """Why a parsed line is not a record the readers can use (``None``: it is one)."""
    if not isinstance(record, dict):
        return f"a record is a JSON object, got {type(record).__name__}"
    kind = record.get("type")
    if not isinstance(kind, str):
        return f"a record's 'type' is a string, got {kind!r}"
    tick = record.get("tick", 0)
    if isinstance(tick, bool) or not isinstance(tick, int) or tick < 0:
        return f"'tick' is a whole number >= 0, got {tick!r}"
    t = record.get("t", 0.0)
    if isinstance(t, bool) or not isinstance(t, int | float) or not math.isfinite(t):
        return f"'t' is a finite number of seconds, got {t!r}"
    return None


def _check_header(record: Any, where: str) -> None:
    if not isinstance(record, dict) or record.get("type") != "header":
        kind = record.get("type") if isinstance(record, dict) else type(record).__name__
        raise JournalError(f"{where}: the first record is {kind!r}, not a header")
    version = record.get("format")
    if isinstance(version, bool) or not isinstance(version, int) or version < 1:
        raise JournalError(f"{where}: the header has no journal format version (got {version!r})")
    if version > FORMAT:
        raise JournalError(
            f"{where}: journal format {version} is newer than this tracer-bt reads "
            f"(format {FORMAT}); upgrade tracer-bt to replay it"
        )


def read_journal(path: str | Path, problems: list[str] | None = None) -> Iterator[dict[str, Any]]:
    """Yield the records of a journal, skipping (and reporting) lines that are not records.

    A line that is not JSON, or not a record (not an object, no string ``type``, a ``tick``
    that is not a whole number, a ``t`` that is not finite), is skipped and described in
    ``problems`` as ``file:line: why`` - a torn last line (a crash mid-write) says so.

    Args:
        path: the journal file, or the run folder holding ``journal.jsonl``.
        problems: where the skipped lines are described (``None``: not reported).

    Raises:
        JournalError: the file is missing or unreadable, its first record is not a header, or
            the header's format version is missing or newer than :data:`FORMAT`.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "journal.jsonl"
    if not path.is_file():
        raise JournalError(
            f"no journal at {str(path)!r} (expected runs/<tree>-<time>/journal.jsonl)"
        )
    found = problems if problems is not None else []
    try:
        with path.open(encoding="utf-8", errors="replace") as f:
            first, torn = True, None
            for number, line in enumerate(f, 1):
                line = line.strip()
                if not line:
                    continue
                if torn is not None:  # a bad line with lines after it: corrupt, not torn
                    found.append(f"{path}:{torn[0]}: not JSON ({torn[1]}); skipped")
                    torn = None
                try:
                    record = json.loads(line)
                except (json.JSONDecodeError, RecursionError) as exc:
                    if first:
                        raise JournalError(f"{path}:{number}: not JSON ({exc})") from exc
                    torn = (number, getattr(exc, "msg", "nested too deep"))
                    continue
                if first:
                    _check_header(record, f"{path}:{number}")
                    first = False
                    yield record
                    continue
                problem = _record_problem(record)
                if problem:
                    found.append(f"{path}:{number}: {problem}; skipped")
                    continue
                yield record
    except OSError as exc:
        raise JournalError(f"cannot read {path}: {exc.strerror or exc}") from exc
    if torn is not None:
        found.append(f"{path}:{torn[0]}: a torn last line (the run stopped mid-write); skipped")
    if first:
        raise JournalError(f"{path}: empty journal")
