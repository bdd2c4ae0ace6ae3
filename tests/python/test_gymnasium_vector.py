"""areq.EnvPool is a gymnasium.vector.VectorEnv (DESIGN §2 EnvPool, §7; docs/python.md
"Gymnasium"): its metadata declares next-step auto-reset, its single spaces carry the agent
axis and batch into its batched spaces as Gymnasium batches them, reset(seed=...) restarts the
episode sequences, close() releases it, copy= chooses views or fresh arrays, Gymnasium's passive
observation checks hold, and Gymnasium's vector wrappers (RecordEpisodeStatistics,
FlattenObservation) work on it with results checked against an independent count."""

import warnings

import numpy as np
import pytest

from conftest import require

gymnasium = require("gymnasium")
from gymnasium.utils.passive_env_checker import check_obs, check_space  # noqa: E402
from gymnasium.vector import AutoresetMode, VectorEnv  # noqa: E402
from gymnasium.vector.utils import batch_space  # noqa: E402
from gymnasium.wrappers.vector import FlattenObservation, RecordEpisodeStatistics  # noqa: E402

import areq  # noqa: E402

OBS_KEYS = ["local_map", "local_goals", "local_goals_count", "goal_dist"]


def test_is_a_vector_env_with_agent_axis_spaces():
    pool = areq.EnvPool("default", num_envs=3, num_threads=1, seed=0)
    assert isinstance(pool, VectorEnv) and pool.unwrapped is pool
    assert pool.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert pool.num_envs == 3 and pool.render_mode == "ansi"
    n, f, K = 4, 11, 16
    single = pool.single_observation_space
    assert isinstance(single, gymnasium.spaces.Dict)
    assert {k: single[k].shape for k in OBS_KEYS} == {
        "local_map": (n, 2, f, f), "local_goals": (n, K, 2), "local_goals_count": (n,),
        "goal_dist": (n, 8)}
    assert pool.single_action_space == gymnasium.spaces.MultiDiscrete([5] * n, dtype=np.int32)
    assert pool.observation_space == batch_space(single, 3)
    assert pool.action_space == batch_space(pool.single_action_space, 3)
    assert pool.action_space.shape == (3, n) and pool.action_space.dtype == np.int32
    for space in (single, pool.single_action_space, pool.observation_space, pool.action_space,
                  pool.state_space):
        check_space(space, "space", lambda s: None)  # Gymnasium's structural checks
    assert "areq.EnvPool('default', num_envs=3" in repr(RecordEpisodeStatistics(pool))


def test_passive_checks_on_reset_and_step():
    pool = areq.EnvPool("small", num_envs=4, num_threads=2, seed=1, teammate_offsets=True,
                        goal_dist_unit="view_radius")
    pool.action_space.seed(0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # Gymnasium's checker warns on mismatches
        obs, info = pool.reset(seed=5)
        check_obs(obs, pool.observation_space, "reset")
        for _ in range(120):
            actions = pool.action_space.sample()
            assert actions.dtype == np.int32 and actions.flags.c_contiguous  # used in place
            obs, reward, terminated, truncated, info = pool.step(actions)
            check_obs(obs, pool.observation_space, "step")
            assert pool.observation_space.contains(obs)
            assert reward.shape == terminated.shape == truncated.shape == (4,)
            assert terminated.dtype == truncated.dtype == np.bool_
            assert np.all(np.isfinite(reward))


def test_reset_seed_restarts_every_sequence():
    seed = 42
    pool = areq.EnvPool("small", num_envs=3, num_threads=2, seed=0)
    obs, info = pool.reset(seed=seed, copy=True)
    assert pool.seed == seed and pool.np_random_seed == seed
    np.testing.assert_array_equal(info["episode_index"], [0, 0, 0])
    # Env j now plays episode 0 of derive_seed(seed, j, .): GapEnv with that episode seed.
    for j in range(3):
        single = areq.GapEnv("small")
        obs_j, _ = single.reset(options={"episode_seed": areq.derive_seed(seed, j, 0)})
        for k in OBS_KEYS:
            np.testing.assert_array_equal(obs[k][j], np.stack([obs_j[a][k] for a in single.agents]))
    rng = np.random.default_rng(0)
    for _ in range(70):  # past an auto-reset
        pool.step(rng.integers(0, 5, size=(3, 2)))
    again, info = pool.reset(seed=seed)
    for k in OBS_KEYS:
        np.testing.assert_array_equal(again[k], obs[k])
    np.testing.assert_array_equal(info["episode_index"], [0, 0, 0])
    _, info = pool.reset()  # no seed: the sequence goes on
    np.testing.assert_array_equal(info["episode_index"], [1, 1, 1])
    with pytest.raises(ValueError, match=r"seed = -1 is invalid: expected an integer in"):
        pool.reset(seed=-1)


def test_record_episode_statistics_matches_an_independent_count():
    B = 6
    pool = areq.EnvPool("small", num_envs=B, num_threads=2, seed=3, n_goals=3, size=6)
    env = RecordEpisodeStatistics(pool, buffer_length=1000)
    rng = np.random.default_rng(1)
    _, info = env.reset(seed=7)
    returns, lengths = np.zeros(B), np.zeros(B, int)
    expected_r, expected_l, recorded_r, recorded_l = [], [], [], []
    for _ in range(300):
        obs, reward, terminated, truncated, info = env.step(rng.integers(0, 5, size=(B, 2)))
        first = info["is_first"]  # next-step auto-reset: this row started a new episode
        returns[first], lengths[first] = 0.0, 0
        returns[~first] += reward[~first]
        lengths[~first] += 1
        done = terminated | truncated
        np.testing.assert_array_equal(lengths[done], info["episode_step"][done])
        expected_r += returns[done].tolist()
        expected_l += lengths[done].tolist()
        if done.any():
            np.testing.assert_array_equal(info["_episode"], done)
            recorded_r += info["episode"]["r"][done].tolist()
            recorded_l += info["episode"]["l"][done].tolist()
    assert len(expected_r) > 20  # episodes both terminate (3 goals) and truncate (50 steps)
    np.testing.assert_allclose(recorded_r, expected_r)
    np.testing.assert_array_equal(recorded_l, expected_l)
    assert list(env.return_queue) == pytest.approx(expected_r)
    assert list(env.length_queue) == expected_l


def test_flatten_observation_wrapper():
    pool = areq.EnvPool("small", num_envs=2, num_threads=1, seed=4)
    flat = FlattenObservation(pool)
    obs, _ = flat.reset(seed=1)
    raw, _ = areq.EnvPool("small", num_envs=2, num_threads=1, seed=4).reset(seed=1)
    space = pool.single_observation_space
    assert obs.shape == (2, gymnasium.spaces.flatdim(space))
    for j in range(2):
        expected = gymnasium.spaces.flatten(space, {k: raw[k][j] for k in OBS_KEYS})
        np.testing.assert_array_equal(obs[j], expected)


def test_copy_semantics():
    rng = np.random.default_rng(2)
    views = areq.EnvPool("small", num_envs=2, num_threads=1, seed=0)
    copies = areq.EnvPool("small", num_envs=2, num_threads=1, seed=0, copy=True)
    a, _ = views.reset()
    b, _ = copies.reset()
    actions = rng.integers(0, 5, size=(2, 2), dtype=np.int32)
    a2 = views.step(actions)[0]
    b2 = copies.step(actions)[0]
    for k in OBS_KEYS:
        assert a2[k] is a[k] and not a2[k].flags.writeable  # the pool's buffer, overwritten
        assert b2[k] is not b[k] and b2[k].flags.writeable  # fresh each call
        np.testing.assert_array_equal(a2[k], b2[k])
    assert views.step(actions, copy=True)[0]["goal_dist"] is not a["goal_dist"]
    view = copies.step(actions, copy=False)[0]["goal_dist"]
    assert copies.step(actions, copy=False)[0]["goal_dist"] is view
    with pytest.raises(TypeError, match=r"copy = 1 is invalid: expected True or False"):
        areq.EnvPool("small", num_envs=1, copy=1)


def test_close():
    pool = areq.EnvPool("small", num_envs=2, num_threads=2, seed=0)
    obs, _ = pool.reset()
    kept = obs["local_map"]
    before = kept.copy()
    pool.close()
    assert pool.closed
    pool.close()  # twice is fine
    np.testing.assert_array_equal(kept, before)  # returned views stay readable
    with pytest.raises(RuntimeError, match=r"EnvPool.step: the pool is closed"):
        pool.step(np.zeros((2, 2), np.int32))
    with pytest.raises(RuntimeError, match=r"EnvPool.reset: the pool is closed"):
        pool.reset()


def test_reset_options():
    pool = areq.EnvPool("small", num_envs=2, num_threads=1, seed=0)
    plain = areq.EnvPool("small", num_envs=2, num_threads=1, seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # unknown keys are ignored without a word
        obs, _ = pool.reset(options={"x": 1})
    plain_obs, _ = plain.reset()
    for key in obs:  # and change nothing: the same first episodes as a reset without options
        np.testing.assert_array_equal(obs[key], plain_obs[key])
    with pytest.raises(ValueError, match=r"options\['reset_mask'\] is not supported"):
        pool.reset(options={"reset_mask": np.array([True, False])})
    with pytest.raises(TypeError, match=r"options = 3 is invalid: expected a dict or None"):
        pool.reset(options=3)


def test_render_returns_every_env():
    pool = areq.EnvPool("small", num_envs=3, num_threads=1, seed=0)
    pool.reset()
    frames = pool.render()
    assert isinstance(frames, tuple) and len(frames) == 3
    assert frames[1] == pool.render(1) and frames[0] != frames[1]
