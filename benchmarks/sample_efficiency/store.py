"""The finished runs of the sample-efficiency benchmark: the ``runs_<task>.jsonl`` store, the
keys a run is resumed by, and the dense reference that ``reference.py`` records beside the runs.

One module owns the file format, so that the harness, which writes it, and ``reference.py``, which
reads it back for its candidates, cannot drift apart.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from learners import TaskSpec


def run_key(task: str, learner: str, seed_index: int, config: dict[str, Any]) -> str:
    """The resume key of one run: everything that changes its result."""
    blob = json.dumps({"task": task, "learner": learner, "seed_index": seed_index, **config}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def baseline_key(task: str, label: str, index: int, params: NDArray[np.float64], config: dict[str, Any]) -> str:
    """The resume key of a fixed baseline set: its parameters are part of it, so that a new
    reference is judged again instead of read back."""
    return run_key(task, label, index, {**config, "params": [float(v) for v in params]})


def load_runs(path: Path) -> dict[str, dict[str, Any]]:
    """The finished runs of a ``runs_<task>.jsonl`` file, by key (a torn last line is ignored)."""
    runs: dict[str, dict[str, Any]] = {}
    if path.exists():
        for line in path.read_text(encoding="utf-8").splitlines():
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue
            runs[record["key"]] = record
    return runs


def same_settings(recorded: dict[str, Any], current: dict[str, Any]) -> bool:
    """Whether a finished run's settings match the learner's: equal on every key both have.
    Keys on one side only are derived at run time (CMA-ES's ``batch``), or were added later with
    the earlier behaviour as default, or removed with the behaviour kept (the online KDE's
    ``recommend_rule``, recorded as ``"crate"``)."""
    a = json.loads(json.dumps(recorded, default=json_default))
    b = json.loads(json.dumps(current, default=json_default))
    return all(a[k] == b[k] for k in a.keys() & b.keys())


def append_record(path: Path, record: dict[str, Any]) -> None:
    with path.open("a", encoding="utf-8") as handle:
        handle.write(json.dumps(record, default=json_default) + "\n")


def json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


def reference_path(out: Path, task: str) -> Path:
    """Where the reference of ``task`` is written (``<out>/reference_<task>.json``)."""
    return Path(out) / f"reference_{task}.json"


def load_reference(out: Path, spec: TaskSpec) -> NDArray[np.float64] | None:
    """The recorded reference set of ``spec`` in ``out``, ``None`` when there is none.

    Raises:
        ValueError: a reference of another preset or box.
    """
    path = reference_path(out, spec.name)
    if not path.exists():
        return None
    data = json.loads(path.read_text())
    if (data["preset"], data["box"]) != (spec.preset, spec.box):
        raise ValueError(f"{path} is for preset {data['preset']!r}, box {data['box']!r}, not {spec.preset!r}, {spec.box!r}")
    return np.asarray(data["chosen"]["params"], dtype=np.float64)
