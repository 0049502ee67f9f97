"""The bench's progress: a tqdm bar with ETA on a terminal, a line per episode otherwise.

The bar is drawn from the start (0 of N), so a bench that will take a night says so after its
first episodes. A failed episode is always reported on its own line with the command line
that repeats it. Without a terminal (a log file, CI) or without tqdm installed
(``pip install 'tracer-bt[bench]'``), each finished episode prints one line with the elapsed
time and the ETA.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

from tracer_bt.bench.harness import EpisodeResult
from tracer_bt.terminal import printable

__all__ = ["Progress", "duration"]


def duration(seconds: float) -> str:
    """``75 -> "1m15s"``, ``3725 -> "1h02m"``: short enough for a progress line."""
    s = int(round(seconds))
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s // 3600}h{s % 3600 // 60:02d}m"


def _line(r: EpisodeResult) -> str:
    verdict = "pass" if r.passed else "FAIL"
    value = "-" if r.value is None else f"{r.value:.4g}"
    text = (
        f"{r.task} {r.texture} {r.perception}+{r.vlm} e{r.episode} seed {r.seed}: {verdict} "
        f"{r.measure or 'measure'}={value} sim {r.sim_time_s:.1f}s wall {r.episode_wall_s:.0f}s"
    )
    if not r.passed:
        return f"{printable(text)} ({printable(r.reason or r.outcome)})\n  repeat: {r.repeat}"
    return printable(text)


class Progress:
    """Reports finished episodes of ``total``; call :meth:`close` at the end.

    Args:
        total: episodes in the bench.
        stream: where it writes (stdout by default, as ``tracer-bt run``'s progress lines).
        bar: draw a tqdm bar (``None``: when ``stream`` is a terminal and tqdm is installed).
    """

    def __init__(self, total: int, stream: TextIO | None = None, bar: bool | None = None):
        self.total = total
        self.done = 0
        self.passed = 0
        self.stream = stream if stream is not None else sys.stdout
        self.start = time.monotonic()
        self._bar: Any = None
        if bar is None:
            bar = bool(getattr(self.stream, "isatty", lambda: False)())
        if bar:
            try:
                from tqdm import tqdm
            except ImportError:  # plain lines
                pass
            else:
                self._bar = tqdm(total=total, file=self.stream, unit="episode", dynamic_ncols=True,
                                 smoothing=0.1, desc="bench")  # fmt: skip
                self._bar.refresh()

    def eta_s(self) -> float | None:
        """Seconds left at the pace so far (``None`` before the first episode)."""
        if self.done == 0:
            return None
        elapsed = time.monotonic() - self.start
        return elapsed / self.done * (self.total - self.done)

    def __call__(self, result: EpisodeResult) -> None:
        self.done += 1
        self.passed += result.passed
        if self._bar is not None:
            self._bar.set_postfix_str(f"{self.passed}/{self.done} passed", refresh=False)
            self._bar.update(1)
            if not result.passed:
                self._bar.write(_line(result), file=self.stream)
            return
        eta = self.eta_s()
        elapsed = duration(time.monotonic() - self.start)
        left = "-" if eta is None else duration(eta)
        print(f"[{self.done}/{self.total}] {_line(result)}  (elapsed {elapsed}, ETA {left})",
              file=self.stream, flush=True)  # fmt: skip

    def close(self) -> None:
        """Finish the bar (a no-op for plain lines)."""
        if self._bar is not None:
            self._bar.close()
