"""The deposit from Python: two steps, the bottle carried between them, vector environments whose
sub-environments stand at different stages, seeds."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest

import bottlegym
from bottlegym.evaluation import evaluate_policy
from helpers import CONTROL_IDS, DEPOSIT_ID

#: A Pick-Up that holds the bottle and an insertion, physical units (m, rad).
HOLDS = [0.0, -0.045, 0.3, -0.0115, 0.5445]
#: Xpu = 0: the fork stops 5 cm short of the neck.
MISSES = [0.0, 0.0, 0.0, -0.0115, 0.5445]


@pytest.fixture(scope="module")
def env() -> bottlegym.BottleDepositEnv:
    return gym.make(DEPOSIT_ID).unwrapped


def test_an_episode_carries_the_bottle_from_the_pick_up_into_the_insertion(env: bottlegym.BottleDepositEnv) -> None:
    obs, info = env.reset(seed=0)
    assert obs.shape == (13,) and obs[0] == 0.0 and info["stage"] == "pick_up"
    action = env.to_normalized(HOLDS)
    obs, reward, terminated, truncated, one = env.step(action)
    assert (terminated, truncated, obs[0]) == (False, False, 1.0)
    assert one["stage"] == "pick_up" and one["success"] and not one["deposit_success"]
    np.testing.assert_allclose(one["params"], HOLDS)
    carried = one["carried_bottle_in_gripper"]
    # The observation's held bottle is the carried one as its marker shows it: within the noise.
    assert np.abs(obs[7:10] - carried[:3]).max() < 0.01
    _, _, terminated, _, two = env.step(action)
    assert terminated and two["stage"] == "peg_in_hole"
    np.testing.assert_array_equal(two["true_bottle_in_gripper"], carried)
    assert two["deposit_success"] == two["success"] == two["is_success"]
    with pytest.raises(bottlegym.ResetNeeded):
        env.step(action)


def test_a_missed_pick_up_ends_the_deposit(env: bottlegym.BottleDepositEnv) -> None:
    env.reset(seed=1)
    _, reward, terminated, truncated, info = env.step(env.to_normalized(MISSES))
    assert terminated and not truncated and reward == 0.0
    assert info["failure_cause"] == "missed" and not info["deposit_success"]
    assert "carried_bottle_in_gripper" not in info


def test_a_vector_env_steps_sub_environments_at_different_stages() -> None:
    envs = gym.make_vec(DEPOSIT_ID, num_envs=2, vectorization_mode="vector_entry_point")
    single = gym.make(DEPOSIT_ID).unwrapped
    actions = np.stack([single.to_normalized(HOLDS), single.to_normalized(MISSES)]).astype(np.float32)
    envs.reset(seed=3)
    _, _, terminated, _, info = envs.step(actions)
    np.testing.assert_array_equal(terminated, [False, True])
    # Sub-environment 0 inserts while 1 starts its next deposit (gymnasium's next-step autoreset).
    _, _, terminated, _, info = envs.step(actions)
    assert list(info["stage"]) == ["peg_in_hole", "pick_up"]
    assert info["params"].shape == (2, 5)
    assert terminated[0] and info["_true_hole"].tolist() == [True, False]
    envs.close()


def test_evaluations_do_not_depend_on_the_number_of_envs(env: bottlegym.BottleDepositEnv) -> None:
    action = env.to_normalized(HOLDS).astype(np.float32)

    def fixed(obs: np.ndarray) -> np.ndarray:
        return np.tile(action, (len(obs), 1))

    runs = [
        [(e.success, e.episode_return, e.length) for e in evaluate_policy(fixed, DEPOSIT_ID, 6, 500, num_envs=n).episodes]
        for n in (1, 4)
    ]
    assert runs[0] == runs[1]
    assert {length for _, _, length in runs[0]} <= {1, 2}


def test_a_pickled_deposit_comes_back_at_its_pick_up(env: bottlegym.BottleDepositEnv) -> None:
    obs0, _ = env.reset(seed=7)
    env.step(env.to_normalized(HOLDS))
    copy = pickle.loads(pickle.dumps(env))
    # The running episode comes back drawn again, waiting for its Pick-Up.
    _, _, terminated, _, info = copy.step(copy.to_normalized(HOLDS))
    assert info["stage"] == "pick_up" and not terminated


def test_the_deposit_needs_the_fork_grasp() -> None:
    with pytest.raises(bottlegym.ConfigError, match=r"peg_in_hole\.scene\.grasp\.model"):
        bottlegym.BottleDepositEnv(preset="v0")
    with pytest.raises(bottlegym.ConfigError, match=r"reward\.pick_up_weight"):
        bottlegym.BottleDepositEnv(config={"reward": {"pick_up_weight": 2.0}})


def test_each_action_has_its_own_configuration_table() -> None:
    quiet = {"noise": {"model": "none"}}
    env = bottlegym.BottleDepositEnv(config={"pick_up": quiet, "peg_in_hole": quiet})
    _, info = env.reset(seed=0)
    np.testing.assert_array_equal(info["perceived_bottle"], info["true_bottle"])
    env.step(env.to_normalized(HOLDS))
    _, _, _, _, two = env.step(env.to_normalized(HOLDS))
    np.testing.assert_array_equal(two["perceived_bottle_in_gripper"], two["true_bottle_in_gripper"])
    np.testing.assert_array_equal(two["perceived_hole"], two["true_hole"])


# The closed-loop deposit (``bottlegym/BottleDepositControl-v0``).

#: The Pick-Up the sample-efficiency benchmark's reference chose, and the insertion.
NEAR_PALM = [0.0033, -0.0397, 0.0035, -0.0115, 0.5445]


def _run_primitive(env: gym.Env, seed: int, params: list[float]) -> list[dict]:
    """The paper's primitive with the deposit's five parameters, to the episode's end: each
    step's info."""
    from bottlegym.policies import PaperPrimitive

    policy = PaperPrimitive(env, params)
    obs, _ = env.reset(seed=seed)
    infos = []
    while True:
        obs, _, terminated, truncated, info = env.step(policy(obs))
        infos.append(info)
        if terminated or truncated:
            return infos


def test_the_closed_loop_deposit_runs_the_primitive_through_both_stages() -> None:
    env = gym.make(CONTROL_IDS[2], obs_mode="state+ft")
    assert env.observation_space.shape == (26,)
    ends = []
    for seed in range(4):
        infos = _run_primitive(env, seed, NEAR_PALM)
        stages = [info["stage"] for info in infos]
        # The Pick-Up's steps, then the insertion's; the handover reports the carry.
        handover = stages.index("peg_in_hole") - 1
        assert set(stages[: handover + 1]) == {"pick_up"} and set(stages[handover + 1 :]) == {"peg_in_hole"}
        assert infos[handover]["success"] and not infos[handover]["carry_dropped"]
        np.testing.assert_array_equal(infos[handover]["true_bottle_in_gripper"], infos[handover]["carried_bottle_in_gripper"])
        end = infos[-1]
        assert end["is_success"] == end["deposit_success"] == end["success"]
        ends.append(end["deposit_success"])
    # The one-step deposit with these parameters deposits most bottles; so does the closed loop.
    assert sum(ends) >= 2, ends
    # Random actions do not pick the bottle up.
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    for _ in range(400):
        obs, _, terminated, truncated, info = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        if terminated or truncated:
            break
    assert info["stage"] == "pick_up" and not info["deposit_success"]


def test_the_closed_loop_deposit_primitive_needs_all_five_parameters() -> None:
    env = gym.make(CONTROL_IDS[2]).unwrapped
    env.reset(seed=0)
    with pytest.raises(bottlegym.InvalidAction, match="x_pih_m"):
        env.primitive_actions(NEAR_PALM[:3])
    assert env.primitive_actions(NEAR_PALM).shape[1] == 6


#: The insertion's hand on a spring far too soft to hold the bottle: the Pick-Up (which does not
#: read ``compliance``) succeeds, the carry drops the bottle.
SOFT_HAND = {"peg_in_hole": {"scene": {"compliance": {"model": "spring", "linear_stiffness_n_per_m": 1.0}}}}


def test_a_bottle_dropped_on_the_carry_ends_either_deposit_as_a_failure() -> None:
    one = gym.make(DEPOSIT_ID, config=SOFT_HAND).unwrapped
    one.reset(seed=0)
    _, _, terminated, _, info = one.step(one.to_normalized(NEAR_PALM))
    assert terminated and info["carry_dropped"], info
    assert not info["success"] and not info["is_success"] and info["failure_cause"] == "carry_dropped"
    closed = gym.make(CONTROL_IDS[2], config=SOFT_HAND)
    end = _run_primitive(closed, 0, NEAR_PALM)[-1]
    assert end["stage"] == "pick_up" and end["carry_dropped"], end
    assert not end["is_success"] and end["failure_cause"] == "carry_dropped"
