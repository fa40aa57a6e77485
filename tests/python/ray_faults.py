"""Failing Ray tasks for the tests of ``bottlegym.distributed``, kept out of the package.

``failing_chunks`` wraps the package's chunk task so that its first attempts raise. Ray ships a
task's function to its workers with cloudpickle; this module is registered to be pickled by
value, so the workers need not import it (it is not on their path).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import bottlegym.distributed
import ray

ray.cloudpickle.register_pickle_by_value(__import__(__name__))

ChunkTask = Callable[[Mapping[str, Any], Sequence[int], int], list[str]]


def failing_chunks(marks: Path, times: int, only_sets: Sequence[int] = ()) -> ChunkTask:
    """The package's chunk task whose first ``times`` attempts of a chunk holding one of
    ``only_sets`` (every chunk when empty) raise; each chunk's attempts are counted in a file of
    ``marks`` (workers share no memory, and a retry may run in another worker process)."""
    original = bottlegym.distributed._run_chunk
    directory = str(marks)

    def run_chunk(args: Mapping[str, Any], sets: Sequence[int], threads: int) -> list[str]:
        if not only_sets or set(only_sets) & set(sets):
            marker = Path(directory) / f"attempts-{sets[0]}"
            attempts = int(marker.read_text()) if marker.exists() else 0
            marker.write_text(str(attempts + 1))
            if attempts < times:
                raise RuntimeError(f"injected failure {attempts + 1} of chunk starting at set {sets[0]}")
        return original(args, sets, threads)

    return run_chunk
