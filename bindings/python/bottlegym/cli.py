"""The ``bottlegym`` command line from Python.

``python -m bottlegym ...`` (and the ``bottlegym`` script that ``pip install bottlegym``
installs) runs the same command line as the Rust binary, built into the extension: ``episode``,
``demo``, ``reproduce``, with the same flags and output (``python -m bottlegym --help``).

``reproduce --executor ray`` shares the reproduction's two sweeps out on Ray first
(:func:`bottlegym.distributed.fill_results`: chunks of parameter sets as Ray tasks, the same
seeds, finished chunks saved as they arrive), then runs the reproduction, which finds every set
done and goes on to the KDEs, figures and reports. Its files are those of a local run with the
same arguments, bit for bit; a killed run resumes when started again::

    ray start --head                      # once per machine of the cluster (see Ray's docs)
    python -m bottlegym reproduce --executor ray --address auto --scale full
"""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Sequence

from bottlegym import _bottlegym
from bottlegym._bottlegym import BottlegymError, ConfigError

__all__ = ["main"]

#: The program name the command line reports.
PROG = "bottlegym"


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line ``argv`` (without the program name; default ``sys.argv[1:]``) and
    returns the exit code: 0, 1 after an error (printed to stderr), 2 for a usage error."""
    args = [PROG, *(sys.argv[1:] if argv is None else argv)]
    try:
        plan = _bottlegym.cli_ray_plan(args)
    except ConfigError as exc:
        print(f"Error: {exc}", file=sys.stderr)
        return 1
    stopping: threading.Thread | None = None
    if plan is not None:
        code, stopping = _run_on_ray(plan)
        if code:
            return code
    sys.stdout.flush()
    sys.stderr.flush()
    # Ctrl-C stops the Rust run at once, as it stops the binary (a sweep resumes where it
    # stopped); Python's handler would only set a flag that nothing reads until the run ends.
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_DFL) if in_main else None
    try:
        return int(_bottlegym.cli_main(args))
    finally:
        # None: the handler was not set from Python, and cannot be put back from it.
        if in_main and previous is not None:
            signal.signal(signal.SIGINT, previous)
        if stopping is not None:
            stopping.join()


def _run_on_ray(plan: dict) -> tuple[int, threading.Thread | None]:
    """Fills both sweeps' results files on Ray; returns 0, or 1 after printing the error, and the
    thread shutting down a local Ray this started (``None`` when there is none)."""
    from bottlegym.distributed import RayOptions, _ray, fill_results

    keys = ("address", "chunk_size", "num_cpus", "max_retries")
    options = RayOptions.from_mapping({k: plan[k] for k in keys if plan[k] is not None})
    try:
        ray = _ray()
    except ImportError as exc:
        print(f"Error: {exc}", file=sys.stderr)
        return 1, None
    started_here = not ray.is_initialized()
    try:
        for sweep in plan["sweeps"]:
            fill_results(
                sweep["task"],
                sweep["grid"],
                sweep["results_path"],
                repetitions=sweep["repetitions"],
                seed=sweep["seed"],
                config=[sweep["config"]],
                preset=sweep["preset"],
                options=options,
                progress=plan["progress"],
            )
    except BaseException as exc:
        # Nothing runs after a failed sweep: Ray stops before the error is reported.
        if started_here and ray.is_initialized():
            ray.shutdown()
        if not isinstance(exc, (BottlegymError, OSError)):
            raise
        print(f"Error: {exc}", file=sys.stderr)
        return 1, None
    if not (started_here and ray.is_initialized()):
        return 0, None
    # The reproduction's KDEs, figures and robot sets run next, on this machine's cores: give
    # back the ones a local Ray holds. Ray's shut-down mostly waits (up to a second for each of
    # its processes to exit), so it runs beside the reproduction, which is Rust without the GIL,
    # rather than before it.
    stopping = threading.Thread(target=ray.shutdown, name="bottlegym-ray-shutdown")
    stopping.start()
    return 0, stopping
