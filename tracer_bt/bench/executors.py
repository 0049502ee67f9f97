"""Where a bench's episodes run: a local process pool, or Ray (a local instance or a cluster).

Both run whole episodes (:func:`tracer_bt.bench.harness.run_episode`) in worker processes,
``workers`` at a time, and hand each result back as it finishes; the bench puts them in work
order afterwards, so the table does not depend on which executor ran what or when. An
episode's outcome depends only on what it is given (its seed above all), which is why the
same seeds give the same table either way.

The process pool starts its workers with ``spawn``: a forked worker would inherit the
parent's MuJoCo / EGL / torch state (GL contexts and thread pools do not survive a fork). A
module the parent blocks (``sys.modules[name] = None``) is blocked in the workers too, as it
would be in a forked child.

Ray: without an address, a one-machine Ray instance is started (bound to 127.0.0.1, no
dashboard, ``workers`` CPUs) and shut down afterwards; with one, the cluster there is joined
(every node needs tracer-bt installed, and the trees and textures at the same paths). A Ray
instance the caller started already (``ray.init``) is used as it is and left running.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Generator, Iterator, Sequence
from typing import Any, NoReturn

from tracer_bt.bench.harness import EpisodeResult, InputProblem, run_episode
from tracer_bt.bench.plan import Episode
from tracer_bt.errors import TracerError, did_you_mean

__all__ = ["EXECUTORS", "BenchInputError", "WorkerDied", "check_executor", "execute"]

EXECUTORS = ("process", "ray")

OnDone = Callable[[EpisodeResult], None]
_Results = Generator[EpisodeResult | InputProblem, None, None]  # an executor, as finished
#: How long a stopped worker may take to halt its episode and brake [s].
STOP_WAIT_S = 30.0


class BenchInputError(TracerError):
    """An episode met bad input (the same for every episode): the bench stops."""


class WorkerDied(TracerError):
    """A worker process of the pool died mid-episode: the bench stops."""


def _raise(problem: InputProblem, episodes: Sequence[Episode]) -> NoReturn:
    where = episodes[problem.index]
    if problem.module:
        raise ModuleNotFoundError(problem.message, name=problem.module)
    raise BenchInputError(
        f"{where.task} (texture {where.texture.family}, perception {where.perception}, "
        f"vlm {where.vlm}): {problem.message}"
    )


def _init_worker(blocked: Sequence[str]) -> None:
    """Worker initializer: block what the parent blocks (a spawned child starts clean), and
    ignore SIGINT while idle (a run installs its own stop handler while it runs).
    """
    for name in blocked:
        sys.modules.setdefault(name, None)  # type: ignore[arg-type]
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop_workers(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    """Cancel what is queued and SIGINT every worker: a running episode halts its tree and
    brakes, as on Ctrl-C; wait (a while) for them to finish doing so.
    """
    processes = list((getattr(pool, "_processes", None) or {}).values())  # no public list (3.11)
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            with contextlib.suppress(OSError):
                os.kill(process.pid, signal.SIGINT)
    for process in processes:
        process.join(timeout=STOP_WAIT_S)


@contextlib.contextmanager
def _environment(env: dict[str, str]) -> Iterator[None]:
    """``env`` in ``os.environ`` while workers are spawned (they copy it as they start)."""
    before = {name: os.environ.get(name) for name in env}
    os.environ.update(env)
    try:
        yield
    finally:
        for name, value in before.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _worker_env(episodes: Sequence[Episode]) -> dict[str, str]:
    envs = {tuple(sorted(e.env.items())) for e in episodes}
    if len(envs) > 1:
        raise ValueError(f"episodes of one bench with different thread settings: {envs}")
    return dict(envs.pop()) if envs else {}


def _process_pool(episodes: Sequence[Episode], workers: int) -> _Results:
    blocked = sorted(name for name, module in list(sys.modules.items()) if module is None)
    pool = concurrent.futures.ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_init_worker,
        initargs=(blocked,),
    )
    try:
        with _environment(_worker_env(episodes)):  # every worker starts on the first submits
            futures = [pool.submit(run_episode, episode) for episode in episodes]
        for future in concurrent.futures.as_completed(futures):
            try:
                out = future.result()
            except concurrent.futures.BrokenExecutor as exc:  # BrokenProcessPool
                raise WorkerDied(
                    "a bench worker process died (a crash in native code, or killed); "
                    "the episodes finished before it are written"
                ) from exc
            yield out
    except BaseException:  # Ctrl-C, bad input, a dead worker: running episodes stop too
        _stop_workers(pool)
        raise
    finally:
        pool.shutdown(wait=True)


def _ray(episodes: Sequence[Episode], workers: int, address: str | None) -> _Results:
    try:
        import ray
    except ImportError as exc:
        raise ModuleNotFoundError(
            "--executor ray needs Ray: pip install 'tracer-bt[ray]'", name="ray"
        ) from exc
    started = not ray.is_initialized()
    if started and address:
        ray.init(address=address, log_to_driver=False)
    elif started:
        ray.init(num_cpus=workers, include_dashboard=False, _node_ip_address="127.0.0.1",
                 log_to_driver=False)  # fmt: skip
    env = {"env_vars": _worker_env(episodes)}  # workers started with these thread settings
    remote = ray.remote(num_cpus=1, max_retries=0, runtime_env=env)(run_episode)
    queue = list(episodes)
    pending: list[Any] = []
    try:
        while queue or pending:
            while queue and len(pending) < workers:  # at most `workers` episodes in flight
                pending.append(remote.remote(queue.pop(0)))
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


def check_executor(executor: str, address: str | None = None) -> None:
    """Raise :class:`BenchInputError` for an unknown executor or an address without Ray."""
    if executor not in EXECUTORS:
        hint = did_you_mean(executor, EXECUTORS)
        raise BenchInputError(
            f"unknown executor {executor!r}{'; ' + hint if hint else ''} "
            f"(choose from: {', '.join(EXECUTORS)})"
        )
    if address and executor != "ray":
        raise BenchInputError("--address names a Ray cluster: add --executor ray")


def execute(
    episodes: Sequence[Episode],
    *,
    executor: str = "process",
    workers: int = 1,
    address: str | None = None,
    on_done: OnDone | None = None,
) -> list[EpisodeResult]:
    """Run every episode; ``on_done`` hears of each as it finishes; results in work order.

    Raises:
        BenchInputError: an episode met bad input (unknown texture, provider, tree errors).
        ModuleNotFoundError: an episode needs a module that is not installed.
    """
    check_executor(executor, address)
    workers = max(1, workers)
    stream = (
        _ray(episodes, workers, address) if executor == "ray" else _process_pool(episodes, workers)
    )
    results: list[EpisodeResult] = []
    try:
        for out in stream:
            if isinstance(out, InputProblem):
                stream.close()  # stops the workers before the error goes up
                _raise(out, episodes)
            results.append(out)
            if on_done is not None:
                on_done(out)
    finally:  # Ctrl-C, bad input, a failing callback: the workers stop either way
        stream.close()
    return sorted(results, key=lambda r: r.index)
