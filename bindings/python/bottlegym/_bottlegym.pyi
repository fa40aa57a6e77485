"""The native module of bottlegym (Rust, pyo3): environments, vector environments, exceptions.

Use the gymnasium classes of ``bottlegym.envs`` and ``bottlegym.vector``; this module is what they
drive. Actions are normalized (each component in [-1, 1], mapped linearly onto the physical
range ``[low, high]`` of the action's ``BoxBounds``); observations are ``float32``.
"""

from collections.abc import Mapping, Sequence
from typing import Any, final

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "BottlegymError",
    "BoxBounds",
    "ConfigError",
    "InternalError",
    "InvalidAction",
    "InvalidActionType",
    "NativeEnv",
    "NativeOnlineKde",
    "NativeSpiralSearch",
    "NativeVectorEnv",
    "ResetNeeded",
    "__version__",
    "_check_panic_guard",
    "MAX_CHUNK",
    "chunk_sizes",
    "cli_main",
    "cli_ray_plan",
    "config_reference",
    "derive_seed",
    "env_names",
    "evaluate",
    "evaluation_seeds",
    "grid_search",
    "gym_ids",
    "head_camera",
    "keyword_layer",
    "marker_readings",
    "paper_facts",
    "render_marker",
    "run_episodes",
    "solve_marker_pose",
    "sweep_chunk",
    "sweep_pending",
    "task_names",
    "task_parameter_names",
    "vector_seeds",
]

__version__: str
MAX_CHUNK: int

#: A configuration layer: a partial configuration as a nested dict or a TOML string.
_Layer = Mapping[str, Any] | str | None

#: What a vector step returns, ``(observations, rewards, terminated, truncated, info)``,
#: declared once here for ``NativeVectorEnv.step`` and ``bottlegym.vector``, so the two agree.
_VectorStep = tuple[
    NDArray[np.float32], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]
]

class BottlegymError(Exception):
    """Base class of every exception raised by bottlegym."""

class InvalidAction(BottlegymError, ValueError):
    """The action has the wrong shape, or a value that is NaN, infinite or outside [-1, 1]."""

class InvalidActionType(BottlegymError, TypeError):
    """The action is not an array of floating-point numbers."""

class ConfigError(BottlegymError, ValueError):
    """A configuration override, noise setting or reset option is invalid."""

class ResetNeeded(BottlegymError, RuntimeError):
    """step() was called before reset(), or after the episode ended."""

class InternalError(BottlegymError, RuntimeError):
    """A bug inside bottlegym (a Rust panic, caught before it could reach the interpreter)."""

def derive_seed(base: int, index: int) -> int:
    """The seed of run ``index`` of base seed ``base``: an environment's episodes, a sweep's."""

def evaluation_seeds(base: int, episodes: int) -> list[int]:
    """The reset seeds of an evaluation's episodes: episode ``e`` resets with ``base + e``."""

def vector_seeds(base: int, num_envs: int) -> list[int]:
    """The sub-environments' seeds of a vector environment reset with seed ``base``: ``base + i``."""

def env_names() -> list[str]:
    """The names of the native environments, e.g. ``PegInHole``."""

def gym_ids() -> list[tuple[str, str, bool, str | None]]:
    """The registry's gymnasium ids: ``(id, environment name, closed loop, pinned preset)``."""

def config_reference() -> str:
    """Every configuration field with its unit, tags, accepted values and presets' values, as TOML."""

def head_camera() -> tuple[int, int, float]:
    """The head camera the marker study models: ``(width, height, focal_px)``."""

def render_marker(
    white: NDArray[np.bool_],
    side_m: float,
    pose: Sequence[float],
    camera: tuple[int, int, float],
    supersample: int = 4,
) -> NDArray[np.uint8]:
    """A grey image ``(height, width)`` of a marker (``white``: its ``(n, n)`` cells, the border
    included) of side ``side_m`` at ``pose`` ``[x, y, z, rx, ry, rz]`` (marker in camera frame)."""

def marker_readings(
    pose: Sequence[float],
    side_m: float,
    sigma_px: float,
    camera: tuple[int, int, float],
    n: int,
    seed: int,
    shrink_px: float = 0.0,
) -> NDArray[np.float64]:
    """``n`` readings ``(n, 6)`` of the fast marker error model for a marker truly at ``pose``."""

def solve_marker_pose(
    corners: Sequence[Sequence[float]],
    side_m: float,
    guess: Sequence[float],
    camera: tuple[int, int, float],
) -> NDArray[np.float64]:
    """The pose ``[x, y, z, rx, ry, rz]`` that puts a marker's four corners at ``corners`` (``(4, 2)``
    pixels, the renderer's convention), solved from ``guess``."""

def keyword_layer(
    noise_model: str | None = None,
    frame_errors: Sequence[tuple[str, Sequence[float]]] | None = None,
    robot: str | None = None,
) -> str:
    """The configuration layer (TOML) of the keywords ``noise_model``, the fixed errors and
    ``robot``; the rules and messages are the Rust options layer's, shared with the CLI."""

def chunk_sizes(sets: int, slots: float, chunk_size: int | None = None) -> list[int]:
    """The chunk sizes of a sweep's ``sets`` pending sets on ``slots`` task slots (the plan)."""

def task_names() -> list[str]:
    """The task names of the agents, e.g. ``peg_in_hole``."""

def paper_facts(task: str) -> dict[str, Any]:
    """The paper's optimum, lattice, repetitions and simulation count of ``task`` (SI units)."""

def task_parameter_names(task: str) -> list[str]:
    """The parameter names of ``task``, SI units, in the order sweeps and evaluations use."""

def grid_search(
    task: str,
    grid: str | Mapping[str, tuple[float, float, float]],
    repetitions: int | None = None,
    seed: int = 0,
    config: Sequence[_Layer] | None = None,
    threads: int = 0,
    results_path: str | None = None,
    progress: bool = False,
    kde: bool = True,
    preset: str | None = None,
    kde_domain: str = "data",
) -> dict[str, Any]:
    """Sweeps ``task`` over ``grid`` and, with ``kde``, runs the paper's KDE; a dict of arrays."""

def sweep_pending(
    task: str,
    grid: str | Mapping[str, tuple[float, float, float]],
    results_path: str,
    repetitions: int | None = None,
    seed: int = 0,
    config: Sequence[_Layer] | None = None,
    preset: str | None = None,
) -> dict[str, Any]:
    """Creates or checks a sweep's results file; ``pending`` (the sets it lacks), ``n_sets``, ``repetitions``."""

def sweep_chunk(
    task: str,
    grid: str | Mapping[str, tuple[float, float, float]],
    sets: Sequence[int],
    repetitions: int | None = None,
    seed: int = 0,
    config: Sequence[_Layer] | None = None,
    threads: int = 1,
    preset: str | None = None,
) -> list[str]:
    """Runs the sets ``sets`` of a sweep; their results-file rows, in the order of ``sets``."""

def cli_main(argv: Sequence[str]) -> int:
    """Runs the ``bottlegym`` command line ``argv`` (program name first); its exit code."""

def cli_ray_plan(argv: Sequence[str]) -> dict[str, Any] | None:
    """The sweeps ``reproduce --executor ray`` runs on Ray first; ``None`` for other command lines."""

def evaluate(
    task: str,
    params: NDArray[np.float64],
    episodes: int,
    seed: int = 0,
    config: Sequence[_Layer] | None = None,
    threads: int = 0,
    preset: str | None = None,
) -> dict[str, Any]:
    """Runs each row of ``params`` on the same ``episodes`` seeds; a dict of arrays."""

def run_episodes(
    task: str,
    params: NDArray[np.float64],
    seeds: Sequence[int],
    config: Sequence[_Layer] | None = None,
    threads: int = 0,
    preset: str | None = None,
) -> dict[str, Any]:
    """Runs one episode per row of ``params``, row ``k`` seeded ``seeds[k]``; a dict of arrays."""

@final
class NativeOnlineKde:
    """The online KDE learner with action elimination (wrapped by ``bottlegym.agents.OnlineKde``)."""

    def __new__(
        cls,
        task: str,
        grid: str | Mapping[str, tuple[float, float, float]],
        bandwidth_steps: float = 1.0,
        confidence_z: float = 1.96,
        initial_samples: int = 1,
        seed: int = 0,
    ) -> NativeOnlineKde: ...
    def ask(self, n: int) -> NDArray[np.uint64]:
        """The next ``n`` grid indices to run."""
    def tell(self, indices: Sequence[int], outcomes: Sequence[float]) -> None:
        """Reports the outcomes (each in [0, 1]) of episodes run at grid ``indices``."""
    def params(self, indices: Sequence[int]) -> NDArray[np.float64]:
        """The parameters (SI units) of grid points ``indices``, ``(n, n_params)``."""
    def recommend(self) -> int:
        """The recommended grid index."""
    @property
    def parameter_names(self) -> list[str]:
        """The parameter names, SI units."""
    @property
    def grid_shape(self) -> list[int]:
        """Points per parameter."""
    @property
    def mean(self) -> NDArray[np.float64]:
        """The kernel-smoothed mean outcome per grid point."""
    @property
    def lower(self) -> NDArray[np.float64]:
        """The lower confidence bound per grid point."""
    @property
    def upper(self) -> NDArray[np.float64]:
        """The upper confidence bound per grid point."""
    @property
    def alive(self) -> NDArray[np.bool_]:
        """Which grid points are still alive."""
    @property
    def n_alive(self) -> int:
        """How many grid points are alive."""
    @property
    def episodes(self) -> int:
        """Outcomes told so far."""
    @property
    def counts(self) -> NDArray[np.uint64]:
        """Outcomes told per grid point."""

def _check_panic_guard(message: str, threaded: bool = False) -> None:
    """For the tests: panics inside the guard of every environment call (raises InternalError)."""

@final
class NativeSpiralSearch:
    """The force-guided Peg-in-Hole spiral search (wrapped by ``bottlegym.policies``)."""

    def __new__(
        cls, observation_names: list[str], action_high: NDArray[np.floating[Any]]
    ) -> NativeSpiralSearch:
        """The search for an environment with these observation names and action bounds."""
    def act(self, observation: NDArray[np.floating[Any]]) -> NDArray[np.float64]:
        """The next normalized action for an observation."""

@final
class BoxBounds:
    """One box space of a native environment in physical terms (SI units)."""

    @property
    def names(self) -> list[str]:
        """The names of the components, with units (``x_pih_m``)."""
    @property
    def low(self) -> NDArray[np.float64]:
        """The lower bounds (a new array on every read)."""
    @property
    def high(self) -> NDArray[np.float64]:
        """The upper bounds (a new array on every read)."""

@final
class NativeEnv:
    """One native environment (wrapped by ``bottlegym.envs``)."""

    def __new__(
        cls,
        name: str,
        config: Sequence[_Layer] | None = None,
        preset: str | None = None,
        clip_actions: bool = True,
    ) -> NativeEnv:
        """Builds environment ``name`` from configuration layers (later ones override)."""
    def __reduce__(
        self,
    ) -> tuple[type[NativeEnv], tuple[str, list[str], str | None, bool], tuple[int, int, bool]]:
        """Pickling: the class, its construction arguments and its random stream's state."""
    def __setstate__(self, state: tuple[int, int, bool]) -> None:
        """Unpickling: moves the random stream to where the pickled environment's stood."""
    @property
    def name(self) -> str:
        """The environment's name."""
    @property
    def config_toml(self) -> str:
        """The whole configuration in force, as TOML."""
    @property
    def spaces(self) -> tuple[BoxBounds, BoxBounds]:
        """The physical action and observation boxes, ``(action, observation)``."""
    def reset(
        self, seed: int | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Starts an episode (``seed`` reseeds, ``None`` continues the seed)."""
    def step(
        self, action: NDArray[np.floating[Any]]
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Executes a normalized action."""
    @property
    def privileged_names(self) -> list[str]:
        """The names of ``info["privileged"]`` (control environments)."""
    def primitive_actions(self, params: NDArray[np.floating[Any]]) -> NDArray[np.float64]:
        """The normalized actions of the paper's primitive over the current episode."""
    def to_physical(self, action: NDArray[np.floating[Any]]) -> NDArray[np.float64]:
        """The physical action a normalized action maps to."""
    def to_normalized(self, physical: NDArray[np.floating[Any]]) -> NDArray[np.float64]:
        """The normalized action of a physical one."""
    def enable_render(self, options: Mapping[str, Any] | str | None = None) -> float:
        """Turns rendering on; returns the frame rate shown."""
    def render(self, kind: str = "rgb", last: bool = True) -> list[NDArray[Any]]:
        """The frames to show now: ``"rgb"``, ``"depth"`` or ``"roles"`` images."""
    def set_frame_rate(self, fps: float | None) -> float | None:
        """Records a one-step episode's snapshots at ``fps``; returns the rate recorded."""
    def scene_log(self) -> dict[str, Any]:
        """What the environment shows now, as meshes and frames for 3D loggers."""

@final
class NativeVectorEnv:
    """N native environments stepped on Rust threads (wrapped by ``bottlegym.vector``)."""

    def __new__(
        cls,
        name: str,
        num_envs: int,
        config: Sequence[_Layer] | None = None,
        num_threads: int | None = None,
        preset: str | None = None,
        autoreset_mode: str = "NextStep",
        clip_actions: bool = True,
    ) -> NativeVectorEnv:
        """Builds ``num_envs`` copies of environment ``name``."""
    def __reduce__(
        self,
    ) -> tuple[
        type[NativeVectorEnv],
        tuple[str, int, list[str], int | None, str | None, str, bool],
        tuple[list[tuple[int, int, bool]], list[bool]],
    ]:
        """Pickling: the class, its construction arguments and its sub-environments' streams."""
    def __setstate__(self, state: tuple[list[tuple[int, int, bool]], list[bool]]) -> None:
        """Unpickling: moves every sub-environment's stream to where the pickled one's stood."""
    @property
    def name(self) -> str:
        """The environments' name."""
    @property
    def num_envs(self) -> int:
        """The number of sub-environments."""
    @property
    def autoreset_mode(self) -> str:
        """The autoreset mode, as gymnasium's ``AutoresetMode`` value."""
    @property
    def num_threads(self) -> int:
        """The number of threads the sub-environments are stepped on."""
    @property
    def config_toml(self) -> str:
        """The whole configuration in force, as TOML."""
    @property
    def spaces(self) -> tuple[BoxBounds, BoxBounds]:
        """One sub-environment's physical action and observation boxes, ``(action, observation)``."""
    def reset(
        self,
        seed: int | Sequence[int | None] | None = None,
        mask: NDArray[np.bool_] | None = None,
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Resets the sub-environments in ``mask`` (all without one)."""
    def step(
        self,
        actions: NDArray[np.floating[Any]],
    ) -> _VectorStep:
        """Steps every sub-environment, autoresetting by the mode."""
    def enable_render(self, options: Mapping[str, Any] | str | None = None) -> float:
        """Turns rendering on for every sub-environment; returns the frame rate shown."""
    def render(self, kind: str = "rgb") -> list[NDArray[Any]]:
        """Each sub-environment's last frame."""

