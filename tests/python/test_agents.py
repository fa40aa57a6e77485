"""``bottlegym.agents``: the KDE grid search, sweeps and evaluations from Python.

Each result is checked against an independent path: the sweep's statistics against the native
environment stepped episode by episode with the documented seeds, the Pick-Up density against a
numpy product-Gaussian KDE, the evaluation's common random numbers against single sets.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import bottlegym
from bottlegym import agents
from bottlegym._bottlegym import NativeEnv

#: A small Peg-in-Hole grid: 5 x 4 sets.
PIH_GRID = {"x_pih_m": (-0.02, 0.02, 0.01), "phi_pih_rad": (-0.6, 0.6, 0.4)}
#: A small Pick-Up grid: 3 x 3 x 3 sets around the paper's optimum.
PU_GRID = {"h_pu_m": (-0.01, 0.01, 0.01), "x_pu_m": (-0.04, -0.02, 0.01), "phi_pu_rad": (-0.3, 0.3, 0.3)}


def native_episodes(env_name: str, params: np.ndarray, seeds: list[int]) -> list[dict]:
    """The step infos of ``params`` on the native environment, one episode per Rust seed."""
    env = NativeEnv(env_name)
    action = env.to_normalized(np.asarray(params, dtype=np.float64))
    infos = []
    for seed in seeds:
        env.reset(seed)
        infos.append(env.step(action)[4])
    return infos


@pytest.fixture(scope="module")
def pih_result() -> agents.KdeGridResult:
    return agents.KdeGridSearch(task="peg_in_hole", grid=PIH_GRID, repetitions=2).run(seed=5)


@pytest.fixture(scope="module")
def pu_result() -> agents.KdeGridResult:
    return agents.KdeGridSearch(task="pick_up", grid=PU_GRID, repetitions=2).run(seed=9)


def test_sweep_statistics_are_the_native_episodes_with_the_documented_seeds(
    pih_result: agents.KdeGridResult,
) -> None:
    r = pih_result
    assert r.grid_shape == (5, 4) and r.params.shape == (20, 2) and r.episodes == 40
    # Grid order: the last parameter varies fastest.
    np.testing.assert_allclose(r.params[1], [-0.02, -0.2], atol=1e-12)
    for i in [0, 7, 13, 19]:
        seeds = [bottlegym.derive_seed(5, i * 2 + k) for k in range(2)]
        infos = native_episodes("PegInHole", r.params[i], seeds)
        assert r.success_rate[i] == np.mean([info["success"] for info in infos])
        assert r.mean_max_force_n[i] == pytest.approx(np.mean([info["max_force_n"] for info in infos]), rel=1e-12)
    assert r.failure_counts.sum() == r.episodes
    assert r.failure_counts[:, r.failure_causes.index("none")].sum() == round(r.success_rate.sum() * 2)


def test_the_kde_domain_is_kde2ds_default_unless_asked_for_the_lattices_box(tmp_path: Path) -> None:
    # The same sweep (read back from its file) on both domains: kde2d's default widens the
    # lattice's range by a quarter each side, the lattice's box by half a step.
    path = tmp_path / "pih.csv"
    search = {"task": "peg_in_hole", "grid": PIH_GRID, "repetitions": 2, "results_path": path}
    default = agents.KdeGridSearch(**search).run(seed=5)
    tight = agents.KdeGridSearch(**search, kde_domain="lattice").run(seed=5)
    np.testing.assert_array_equal(default.success_rate, tight.success_rate)
    # Data range 0.04 m: the default mesh spans 0.06 m, the lattice's box 0.05 m.
    assert default.x_mesh[-1] - default.x_mesh[0] == pytest.approx(0.06, rel=1e-12)
    assert tight.x_mesh[-1] - tight.x_mesh[0] == pytest.approx(0.05, rel=1e-12)
    with pytest.raises(bottlegym.ConfigError, match="kde_domain = box: one of data, lattice"):
        agents.KdeGridSearch(**search, kde_domain="box").run(seed=5)


def test_peg_in_hole_optimum_is_the_densitys_maximum_inside_the_grid(pih_result: agents.KdeGridResult) -> None:
    r = pih_result
    assert r.density.shape == (256, 256) and r.x_mesh is not None and r.y_mesh is not None
    ix, iy = np.unravel_index(np.argmax(np.where(inside(r), r.density, -np.inf)), r.density.shape)
    assert r.optimum["x_pih_m"] == r.x_mesh[ix] and r.optimum["phi_pih_rad"] == r.y_mesh[iy]
    assert r.optimum["phi_pih_deg"] == pytest.approx(np.degrees(r.optimum["phi_pih_rad"]))
    np.testing.assert_allclose(r.density, r.success_density * r.force_density)
    # The optimum lies where the sweep succeeded.
    best_set = np.argmin((np.abs(r.params - r.optimum_params) / [0.01, 0.4]).sum(axis=1))
    assert r.success_rate[best_set] > 0


def inside(r: agents.KdeGridResult) -> np.ndarray:
    """The mesh nodes inside the swept box."""
    assert r.x_mesh is not None and r.y_mesh is not None
    lo, hi = r.params.min(axis=0) - 1e-12, r.params.max(axis=0) + 1e-12
    in_x = (r.x_mesh >= lo[0]) & (r.x_mesh <= hi[0])
    in_y = (r.y_mesh >= lo[1]) & (r.y_mesh <= hi[1])
    return in_x[:, None] & in_y[None, :]


def test_pick_up_density_is_a_numpy_product_gaussian_kde_of_the_grasp_scores(
    pu_result: agents.KdeGridResult,
) -> None:
    r = pu_result
    steps = np.array([0.01, 0.01, 0.3])
    weights = r.mean_grasp_score / r.mean_grasp_score.sum()
    z = (r.params[:, None, :] - r.params[None, :, :]) / steps
    kernel = np.exp(-0.5 * (z**2).sum(axis=2)) / np.prod(np.sqrt(2 * np.pi) * steps)
    expected = kernel @ weights
    np.testing.assert_allclose(r.density, expected, rtol=1e-9)
    best = int(np.argmax(r.density))
    np.testing.assert_allclose(r.optimum_params, r.params[best])
    assert set(r.optimum) == {"h_pu_m", "x_pu_m", "phi_pu_rad", "phi_pu_deg"}


def test_results_do_not_depend_on_the_thread_count() -> None:
    one = agents.sweep("peg_in_hole", grid=PIH_GRID, repetitions=1, seed=3, threads=1)
    two = agents.sweep("peg_in_hole", grid=PIH_GRID, repetitions=1, seed=3, threads=2)
    np.testing.assert_array_equal(one.success_rate, two.success_rate)
    np.testing.assert_array_equal(one.mean_max_force_n, two.mean_max_force_n)
    other = agents.sweep("peg_in_hole", grid=PIH_GRID, repetitions=1, seed=4, threads=2)
    assert not np.array_equal(one.mean_max_force_n, other.mean_max_force_n)


def test_evaluation_uses_common_random_numbers() -> None:
    sets = np.array([[0.0035, np.radians(5)], [0.02, np.radians(-30)], [-0.01, 0.0]])
    both = agents.evaluate("peg_in_hole", sets, episodes=6, seed=21)
    alone = agents.evaluate("peg_in_hole", sets[1], episodes=6, seed=21, threads=1)
    assert both.params.shape == (3, 2) and alone.params.shape == (1, 2)
    assert alone.success_rate[0] == both.success_rate[1]
    assert alone.mean_max_force_n[0] == both.mean_max_force_n[1]
    # Episode e resets with 21 + e (the evaluators' one rule).
    infos = native_episodes("PegInHole", sets[2], [21 + e for e in range(6)])
    assert both.success_rate[2] == np.mean([info["success"] for info in infos])
    by_name = agents.evaluate("peg_in_hole", {"x_pih_m": -0.01, "phi_pih_rad": 0.0}, episodes=6, seed=21)
    assert by_name.mean_max_force_n[0] == both.mean_max_force_n[2]


def test_pick_up_evaluation_reports_grasp_scores() -> None:
    r = agents.evaluate("pick_up", [0.0025, -0.0275, np.radians(-7.5)], episodes=4, seed=0, noise_model="none")
    infos = native_episodes("PickUp", r.params[0], list(range(4)))
    # noise_model="none" was passed to evaluate only: the native env keeps the paper's noise, so
    # compare with an env built the same way.
    env = NativeEnv("PickUp", [{"noise": {"model": "none"}}])
    env.reset(0)
    info = env.step(env.to_normalized(r.params[0]))[4]
    assert r.mean_grasp_score[0] == pytest.approx(info["grasp_score"], rel=1e-12)
    assert len(infos) == 4


def test_results_path_streams_and_resumes(tmp_path: Path) -> None:
    path = tmp_path / "sweep.csv"
    first = agents.sweep("peg_in_hole", grid=PIH_GRID, repetitions=1, seed=1, results_path=path)
    text = path.read_text()
    assert text.splitlines()[0].startswith("set,x_pih_m,phi_pih_deg") and len(text.splitlines()) == 21
    again = agents.sweep("peg_in_hole", grid=PIH_GRID, repetitions=1, seed=1, results_path=path)
    np.testing.assert_array_equal(first.success_rate, again.success_rate)
    assert path.read_text() == text
    with pytest.raises(bottlegym.ConfigError, match="other arguments"):
        agents.sweep("peg_in_hole", grid=PIH_GRID, repetitions=2, seed=1, results_path=path)


def test_the_gil_is_released_during_a_sweep() -> None:
    ticks = 0
    done = threading.Event()

    def work() -> None:
        agents.sweep("peg_in_hole", grid=PIH_GRID, repetitions=2, seed=0, threads=1)
        done.set()

    thread = threading.Thread(target=work)
    thread.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    thread.join()
    # 40 episodes take well over 100 ms: with the GIL held, this loop could not have run.
    assert ticks > 20


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"task": "pickup"}, bottlegym.ConfigError, "unknown task 'pickup'|unknown task \"pickup\""),
        ({"grid": "coarse"}, bottlegym.ConfigError, '"paper"'),
        ({"grid": {"x_pih_m": (-0.01, 0.01, 0.01)}}, bottlegym.ConfigError, "missing parameter \"phi_pih_rad\""),
        ({"grid": {**PIH_GRID, "z_m": (0, 1, 1)}}, bottlegym.ConfigError, "unknown parameter \"z_m\""),
        ({"grid": {**PIH_GRID, "x_pih_m": (0.01, -0.01, 0.01)}}, bottlegym.ConfigError, "max >= min"),
        ({"grid": {**PIH_GRID, "x_pih_m": "wide"}}, bottlegym.ConfigError, r"grid\[\"x_pih_m\"\] must be a \(min"),
        ({"grid": {**PIH_GRID, "x_pih_m": (-0.1, 0.1, 0.05)}}, bottlegym.InvalidAction, "x_pih_m"),
        ({"repetitions": 0}, ValueError, "repetitions must be an int in \\[1"),
        ({"repetitions": 1.5}, TypeError, "repetitions must be an int"),
        ({"config": {"noise": {"model": "gaussian"}}}, bottlegym.ConfigError, "gaussian"),
        ({"config": {"scene": {"bottle": {"mass_kg": -1.0}}}}, bottlegym.ConfigError, "mass_kg"),
    ],
)
def test_bad_grid_search_arguments_raise_clear_errors(kwargs: dict, error: type, match: str) -> None:
    args = {"task": "peg_in_hole", "grid": PIH_GRID, "repetitions": 1, **kwargs}
    with pytest.raises(error, match=match):
        agents.KdeGridSearch(**args).run(seed=0)


def test_bad_seeds_and_evaluation_arguments_raise_clear_errors() -> None:
    with pytest.raises(bottlegym.ConfigError, match=r"seed must be in \[0, 2\*\*64\)"):
        agents.KdeGridSearch(grid=PIH_GRID).run(seed=-1)
    with pytest.raises(bottlegym.InvalidAction, match=r"shape \(n_sets, 2\)"):
        agents.evaluate("peg_in_hole", np.zeros((2, 3)), episodes=1)
    with pytest.raises(bottlegym.InvalidAction, match=r"params\[0, 1\] \(phi_pih_rad\) = NaN must be finite"):
        agents.evaluate("peg_in_hole", [0.0, np.nan], episodes=1)
    with pytest.raises(bottlegym.InvalidAction, match="phi_pih_rad"):
        agents.evaluate("peg_in_hole", [0.0, 3.0], episodes=1)
    with pytest.raises(ValueError, match="episodes must be an int in \\[1"):
        agents.evaluate("peg_in_hole", [0.0, 0.0], episodes=0)
    with pytest.raises(ValueError, match="missing \\['phi_pih_rad'\\]"):
        agents.evaluate("peg_in_hole", {"x_pih_m": 0.0}, episodes=1)


def test_a_grid_where_nothing_succeeds_says_why_the_kde_failed() -> None:
    far = {"x_pih_m": (0.03, 0.03, 0.005), "phi_pih_rad": (0.7, 0.78, 0.04)}
    with pytest.raises(bottlegym.BottlegymError, match="KDE failed"):
        agents.KdeGridSearch(task="peg_in_hole", grid=far, repetitions=1).run(seed=0)


def test_run_episodes_seeds_each_row_and_matches_the_native_env() -> None:
    params = np.array([[0.0035, np.radians(5)], [0.0035, np.radians(5)], [0.02, np.radians(-40)]])
    seeds = [bottlegym.derive_seed(8, k) for k in range(3)]
    batch = agents.run_episodes("peg_in_hole", params, seeds)
    for k in range(3):
        info = native_episodes("PegInHole", params[k], [seeds[k]])[0]
        assert batch.success[k] == info["success"]
        assert batch.max_force_n[k] == pytest.approx(info["max_force_n"], rel=1e-12)
        # The sweep names the same cause as the environment's own info.
        assert batch.failure_cause[k] == info["failure_cause"]
    with pytest.raises(bottlegym.ConfigError, match="2 seeds for 3 parameter sets"):
        agents.run_episodes("peg_in_hole", params, seeds[:2])
    with pytest.raises(bottlegym.ConfigError, match=r"seed must be in \[0, 2\*\*64\)"):
        agents.run_episodes("peg_in_hole", params, [-1, 0, 0])


def test_online_kde_finds_the_optimum_of_a_known_field_and_eliminates() -> None:
    # An analytic success field on the paper's Peg-in-Hole grid, so the test knows the optimum.
    learner = agents.OnlineKde("peg_in_hole", seed=2)
    assert learner.grid_shape == (13, 46) and learner.n_alive == 598
    rng = np.random.default_rng(0)
    target = np.array([0.01, np.radians(9)])

    def p_success(params: np.ndarray) -> np.ndarray:
        z = (params - target) / [0.008, np.radians(12)]
        return 0.95 * np.exp(-0.5 * (z**2).sum(axis=1))

    for _ in range(40):
        indices, params = learner.ask(64)
        learner.tell(indices, rng.random(len(indices)) < p_success(params))
    assert learner.episodes == 40 * 64
    assert learner.n_alive < 598 / 4
    best = learner.recommend()
    assert abs(best[0] - target[0]) <= 0.005 + 1e-12 and abs(best[1] - target[1]) <= np.radians(4) + 1e-12
    assert learner.alive.sum() == learner.n_alive and learner.counts.sum() == learner.episodes
    assert np.all(learner.lower <= learner.upper)


def test_online_kde_rejects_bad_tells_without_applying_any() -> None:
    learner = agents.OnlineKde("pick_up", grid="smoke")
    indices, _ = learner.ask(2)
    with pytest.raises(bottlegym.ConfigError, match=r"outcomes\[1\] = 1.5: must be a number in \[0, 1\]"):
        learner.tell(indices, [0.5, 1.5])
    with pytest.raises(bottlegym.ConfigError, match=r"indices\[0\] = 175: must be a lattice index in \[0, 175\)"):
        learner.tell([175], [0.0])
    with pytest.raises(bottlegym.ConfigError, match="outcomes has 1 values, expected 2"):
        learner.tell(indices, [0.0])
    assert learner.episodes == 0
    with pytest.raises(bottlegym.ConfigError, match="confidence_z"):
        agents.OnlineKde("peg_in_hole", confidence_z=-1.0)


def test_ctrl_c_stops_a_long_sweep_and_keeps_the_finished_sets(tmp_path: Path) -> None:
    path = tmp_path / "sweep.csv"
    # The paper's grid, 3 repetitions: 1,794 episodes, several seconds even on an idle machine.
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            agents.sweep("peg_in_hole", repetitions=3, seed=0, results_path=path)
    finally:
        timer.cancel()
    rows = path.read_text().splitlines()[1:]
    assert 0 < len(rows) < 598
    assert all(len(row.split(",")) == len(rows[0].split(",")) for row in rows)


def test_the_papers_facts_are_read_from_the_rust_crate() -> None:
    pu, pih = agents.paper_facts("pick_up"), agents.paper_facts("peg_in_hole")
    # §3.3: "157250 individual simulations for the Pick-Up action and 2925 simulations for PiH".
    assert (pu["episodes"], pih["episodes"]) == (157_250, 2_925)
    # §4.1 and §4.3.
    assert pu["optimum"] == pytest.approx((0.0025, -0.0275, np.radians(-7.5)), abs=1e-15)
    assert pih["optimum"] == pytest.approx((0.0035, np.radians(5.0)), abs=1e-15)
    assert pih["second_peak"] == pytest.approx((-0.01, np.radians(-30.0)), abs=1e-15)
    # The paper's grid: 17 x 25 x 37 Pick-Up sets (x 10 = 157,250), Peg-in-Hole by 5 mm and 2°.
    sizes = [round((hi - lo) / step) + 1 for lo, hi, step in pu["lattice"]]
    assert sizes == [17, 25, 37] and np.prod(sizes) * pu["repetitions"] == pu["episodes"]
    assert [axis[2] for axis in pih["lattice"]] == pytest.approx([0.005, np.radians(2.0)])
    with pytest.raises(bottlegym.ConfigError, match="task"):
        agents.paper_facts("juggle")
