"""Sweeps on a Ray cluster: the parameter sets of a sweep shared out in chunks as Ray tasks.

``bottlegym.agents.sweep(..., executor="ray")`` and ``KdeGridSearch(..., executor="ray")`` call
:func:`fill_results`, then finish exactly as a local run resumes one (``results_path``):

1. ``_bottlegym.sweep_pending`` creates the results CSV (or checks that an existing one was made
   with the same arguments) and returns the sets it still lacks;
2. those sets go out in chunks as Ray tasks (``num_cpus`` per task, one Rust thread per CPU), each
   calling ``_bottlegym.sweep_chunk``, which runs its sets with the local sweep's seeds (episode
   ``r`` of set ``i`` is seeded ``derive_seed(seed, i * repetitions + r)``) and returns the
   CSV's rows for them;
3. the driver appends each finished chunk's rows to the CSV as it arrives (flushed, so a killed
   driver keeps every finished chunk; a rerun sends out only the rest);
4. the local sweep then finds every set done and rewrites the file in set order: the CSV is
   byte-identical to a local run with the same arguments, and the KDE is the same.

A task that raises is retried by Ray (``max_retries``); a chunk that still fails is reported in
:class:`ChunksFailed` after every other chunk has finished and been saved.

Ray (PyPI ``ray``) is an optional dependency: ``pip install "bottlegym[ray]"``.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bottlegym import _bottlegym
from bottlegym._bottlegym import BottlegymError, ConfigError

__all__ = ["ChunksFailed", "RayOptions", "chunk_sizes", "fill_results"]

#: The executors the sweeps accept.
EXECUTORS = ("local", "ray")


class ChunksFailed(BottlegymError, RuntimeError):
    """Some chunks of a Ray sweep failed after their retries; every other chunk's rows are saved
    in the results file, and running the sweep again retries only the missing sets.

    Attributes:
        failed: ``(sets, error message)`` of each failed chunk.
        results_path: the results file.
    """

    def __init__(self, message: str, failed: list[tuple[list[int], str]], results_path: Path) -> None:
        super().__init__(message)
        self.failed = failed
        self.results_path = results_path


@dataclass(frozen=True)
class RayOptions:
    """How a sweep runs on Ray (``executor_options``).

    Attributes:
        address: the cluster to connect to when Ray is not initialised yet (``"auto"``: the
            cluster of ``ray start``; ``None``: a local Ray on this machine). An initialised Ray
            is used as it is.
        chunk_size: parameter sets per task; ``None``: guided chunks, each ``1 / (2 · T)`` of
            the sets still left (``T``: the tasks the cluster runs at once, its CPUs over
            ``num_cpus``), 1 to 64 sets (:func:`chunk_sizes`): few tasks while much is left,
            small ones at the end so that the CPUs finish together.
        num_cpus: CPUs each task reserves; the task runs that many Rust threads.
        max_retries: times Ray retries a task that raised or whose worker died.
    """

    address: str | None = None
    chunk_size: int | None = None
    num_cpus: float = 1.0
    max_retries: int = 3

    @classmethod
    def from_mapping(cls, options: Mapping[str, Any] | None) -> RayOptions:
        """Checks ``executor_options`` and builds the options.

        Raises:
            ConfigError: an unknown option or a value out of range.
        """
        options = dict(options or {})
        known = {"address", "chunk_size", "num_cpus", "max_retries"}
        unknown = sorted(set(options) - known)
        if unknown:
            raise ConfigError(f"executor_options: unknown {unknown}; the options are address, chunk_size, num_cpus, max_retries")
        result = cls(**options)
        if result.chunk_size is not None and (not isinstance(result.chunk_size, int) or result.chunk_size < 1):
            raise ConfigError(f"executor_options.chunk_size = {result.chunk_size!r}: must be an integer >= 1 (or None)")
        if not isinstance(result.num_cpus, (int, float)) or not 0 < result.num_cpus <= 1024:
            raise ConfigError(f"executor_options.num_cpus = {result.num_cpus!r}: must be in (0, 1024]")
        if not isinstance(result.max_retries, int) or not 0 <= result.max_retries <= 100:
            raise ConfigError(f"executor_options.max_retries = {result.max_retries!r}: must be an integer in [0, 100]")
        if result.address is not None and not isinstance(result.address, str):
            raise ConfigError(f"executor_options.address = {result.address!r}: must be a string (e.g. 'auto') or None")
        return result


def check_executor(executor: str, options: Mapping[str, Any] | None) -> RayOptions | None:
    """The Ray options for ``executor`` (``None`` for a local run).

    Raises:
        ConfigError: an unknown executor, or options given to the local one.
    """
    if executor not in EXECUTORS:
        raise ConfigError(f"executor = {executor!r}: the executors are {', '.join(map(repr, EXECUTORS))}")
    if executor == "local":
        if options:
            raise ConfigError("executor_options are for executor='ray'; the local executor takes threads=")
        return None
    return RayOptions.from_mapping(options)


def _ray() -> Any:
    try:
        import ray
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError('executor="ray" needs Ray: pip install "bottlegym[ray]" (or pip install ray)') from exc
    return ray


def _run_chunk(args: Mapping[str, Any], sets: Sequence[int], threads: int) -> list[str]:
    """One Ray task: the rows of ``sets`` (runs in a Ray worker). Looked up when a sweep starts,
    so that a test can put a failing one in its place (``tests/python/ray_faults.py``)."""
    return list(_bottlegym.sweep_chunk(sets=list(sets), threads=threads, **args))


#: The largest chunk the default chunking sends out.
#: The most sets a chunk holds (the agents crate's ``chunks::MAX_CHUNK``).
MAX_CHUNK: int = _bottlegym.MAX_CHUNK


def chunk_sizes(sets: int, slots: float, chunk_size: int | None = None) -> list[int]:
    """The sizes, in the order they go out, of the chunks of a sweep of ``sets`` pending sets on
    a cluster that runs ``slots`` tasks at once (its CPUs over each task's ``num_cpus``).

    The plan is the agents crate's (``bottlegym_agents::chunks::chunk_sizes``): with
    ``chunk_size``, chunks of that many sets (the last one what is left); without it, guided
    chunks, each ``1 / (2 · slots)`` of the sets still left, at least 1 and at most
    :data:`MAX_CHUNK`, so that the tasks stay few and the CPUs run out of work at nearly the same
    time. (Ray starts queued tasks in about the order they are sent; it does not promise it.)

    Raises:
        ValueError: ``sets`` below 0, ``slots`` not above 0, or ``chunk_size`` below 1.
    """
    return _bottlegym.chunk_sizes(sets, slots, chunk_size)


def _chunks(pending: Sequence[int], sizes: Sequence[int]) -> list[list[int]]:
    ends = [0, *itertools.accumulate(sizes)]
    # zip(ends, ends[1:]): itertools.pairwise(ends), which Python 3.9 lacks.
    return [list(pending[a:b]) for a, b in zip(ends, ends[1:])]


def fill_results(
    task: str,
    grid: Any,
    results_path: str | os.PathLike[str],
    *,
    repetitions: int | None,
    seed: int,
    config: Sequence[Any],
    preset: str,
    options: RayOptions,
    progress: bool = False,
) -> int:
    """Runs every set the results file lacks on Ray and appends their rows; returns how many sets
    ran. The caller then runs the local sweep on the same file, which only rewrites it in order.

    Raises:
        ChunksFailed: chunks that still failed after their retries (everything else is saved).
        ConfigError, OSError: as the local sweep (invalid arguments; a file made with other
            arguments; a results file that cannot be written).
    """
    path = Path(results_path)
    args = {"task": task, "grid": grid, "repetitions": repetitions, "seed": seed, "config": list(config), "preset": preset}
    plan = _bottlegym.sweep_pending(results_path=str(path), **args)
    pending: list[int] = list(plan["pending"])
    if not pending:
        return 0
    ray = _ray()
    if not ray.is_initialized():
        # Only when the caller has not started Ray: a ray.init() of your own (log_to_driver,
        # runtime_env, namespace) is kept. The workers' logs reach the driver, as Ray's default;
        # the dashboard is off and Ray's own start-up chatter below warnings.
        ray.init(address=options.address, include_dashboard=False, logging_level="WARNING")
    # Tasks that run at once: a task of num_cpus CPUs takes that many of the cluster's.
    slots = max(1.0, float(ray.cluster_resources().get("CPU", 1.0)) / options.num_cpus)
    chunks = _chunks(pending, chunk_sizes(len(pending), slots, options.chunk_size))
    threads = max(1, int(options.num_cpus))
    remote = ray.remote(_run_chunk).options(
        num_cpus=options.num_cpus, max_retries=options.max_retries, retry_exceptions=True
    )
    refs = {remote.remote(args, chunk, threads): k for k, chunk in enumerate(chunks)}
    failed: list[tuple[list[int], str]] = []
    done_sets = 0
    with path.open("a", encoding="utf-8") as handle:
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            k = refs.pop(ready[0])
            try:
                rows = ray.get(ready[0])
            except Exception as exc:  # noqa: BLE001 - every task error is reported, none is lost
                failed.append((chunks[k], str(exc).strip().splitlines()[-1] if str(exc).strip() else repr(exc)))
                continue
            # One write per chunk, flushed: a killed driver leaves whole chunks (the sweep drops
            # a torn last line when it resumes).
            handle.write("".join(f"{row}\n" for row in rows))
            handle.flush()
            done_sets += len(rows)
            if progress:
                print(f"\r{task}: {done_sets}/{len(pending)} sets on Ray", end="", flush=True)
    if progress:
        print()
    if failed:
        lost = sum(len(sets) for sets, _ in failed)
        first_sets, first_error = failed[0]
        raise ChunksFailed(
            f"{len(failed)} of {len(chunks)} Ray tasks failed after {options.max_retries} retries ({lost} sets, the "
            f"first starting at set {first_sets[0]}: {first_error}); the {done_sets} sets that finished are saved in "
            f"{path}, and running the sweep again runs only the missing ones",
            failed,
            path,
        )
    return done_sets
