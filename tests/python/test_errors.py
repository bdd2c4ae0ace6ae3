"""Bad input raises a Python exception whose message names the bad value and what was expected
(STYLE 6): actions of the wrong shape, dtype or range, unknown scenarios and keys, bad
values, stepping a finished env. The messages are the C++ library's where it does the check."""

import warnings

import numpy as np
import pytest

import areq


@pytest.fixture
def pool():
    p = areq.EnvPool("default", num_envs=3, num_threads=1, seed=0)
    p.reset()
    return p


@pytest.mark.parametrize("shape", [(3, 3), (3, 5), (12,), (1, 3, 4), (4, 4)])
def test_pool_action_shape(pool, shape):
    with pytest.raises(ValueError) as e:
        pool.step(np.zeros(shape, np.int32))
    assert str(e.value) == (f"actions have shape {shape}: expected an integer array of shape "
                            "(num_envs, n_agents) = (3, 4)")


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.bool_, np.complex64])
def test_pool_action_dtype(pool, dtype):
    with pytest.raises(TypeError, match=rf"actions have dtype {np.dtype(dtype).name}: expected an "
                                        r"integer array of shape \(num_envs, n_agents\) = \(3, 4\)"):
        pool.step(np.zeros((3, 4), dtype))


def test_pool_action_not_numbers(pool):
    with pytest.raises(TypeError, match=r"actions have dtype <U1: expected an integer array"):
        pool.step([["a"] * 4] * 3)


@pytest.mark.parametrize("value", [5, -1, 7, 2**31 - 1])
def test_pool_action_out_of_range_names_the_entry(pool, value):
    actions = np.zeros((3, 4), np.int32)
    actions[2, 1] = value
    before = pool.step(np.zeros((3, 4), np.int32), copy=True)
    with pytest.raises(ValueError) as e:
        pool.step(actions)
    assert str(e.value) == f"action [2, 1] is {value}, expected an integer in [0, 5)"
    # Every action is checked before any env steps: the pool is as it was.
    np.testing.assert_array_equal(pool.state(), before[4]["state"])
    np.testing.assert_array_equal(pool.step(np.zeros((3, 4), np.int32))[4]["episode_step"],
                                  before[4]["episode_step"] + 1)


@pytest.mark.parametrize("dtype,value", [(np.int64, 2**40), (np.int64, -(2**40)),
                                         (np.uint64, 2**63 + 5), (np.uint32, 2**32 - 1)])
def test_pool_action_beyond_int32_is_not_wrapped(pool, dtype, value):
    actions = np.zeros((3, 4), dtype)
    actions[1, 3] = value
    with pytest.raises(ValueError) as e:
        pool.step(actions)
    assert str(e.value) == f"action [1, 3] is {value}, expected an integer in [0, 5)"


def test_pool_active_mask(pool):
    with pytest.raises(ValueError, match=r"active must be a bool array of shape \(3,\)"):
        pool.step(np.zeros((3, 4), np.int32), active=np.ones(3, np.int32))
    with pytest.raises(ValueError, match=r"active must be a bool array of shape \(3,\)"):
        pool.step(np.zeros((3, 4), np.int32), active=np.ones(4, bool))


def test_pool_constructor_values():
    with pytest.raises(ValueError, match=r"num_envs = 0 is invalid: expected an integer in \[1, 65536\]"):
        areq.EnvPool("default", num_envs=0)
    # A typo's 10**9 envs is refused before anything is allocated.
    with pytest.raises(ValueError, match=r"num_envs = 1000000000 is invalid"):
        areq.EnvPool("default", num_envs=10**9)
    with pytest.raises(ValueError, match=r"num_threads = 0 is invalid: expected an integer >= 1"):
        areq.EnvPool("default", num_envs=2, num_threads=0)
    with pytest.raises(ValueError, match=r"seed = -1 is invalid: expected an integer in \[0, 2\*\*64\)"):
        areq.EnvPool("default", seed=-1)


@pytest.fixture
def env():
    e = areq.GapEnv("default", seed=0)
    e.reset()
    return e


def test_env_action_out_of_range(env):
    actions = {a: 0 for a in env.agents}
    actions["agent_2"] = 5
    with pytest.raises(ValueError) as e:
        env.step(actions)
    assert str(e.value) == "action of agent 2 is 5, expected an integer in [0, 5)"
    actions["agent_2"] = 2**40
    with pytest.raises(ValueError, match=r"action of agent 2 is 1099511627776, expected an integer in \[0, 5\)"):
        env.step(actions)
    assert env.t == 0


@pytest.mark.parametrize("bad", [1.5, "up", None, True, np.float32(2)])
def test_env_action_type(env, bad):
    actions = {a: 0 for a in env.agents}
    actions["agent_1"] = bad
    with pytest.raises(TypeError, match=rf"action of agent_1 is .* \({type(bad).__name__}\): "
                                        r"expected an integer in \[0, 5\)"):
        env.step(actions)


def test_env_action_dict(env):
    with pytest.raises(ValueError, match=r"actions are missing for agents \['agent_3'\]"):
        env.step({"agent_0": 0, "agent_1": 0, "agent_2": 0})
    with pytest.raises(ValueError, match=r"actions name unknown agents \['agent_9'\]: expected "
                                         r"\['agent_0', 'agent_1', 'agent_2', 'agent_3'\]"):
        env.step({**{a: 0 for a in env.agents}, "agent_9": 1})
    with pytest.raises(TypeError, match=r"actions must be a dict \{agent: action\}, got list"):
        env.step([0, 0, 0, 0])
    with pytest.raises(KeyError, match=r"unknown agent 'agent_4'"):
        env.observation_space("agent_4")
    with pytest.raises(KeyError, match=r"unknown agent 'x'"):
        env.action_space("x")


def test_stepping_a_finished_env():
    env = areq.GapEnv("default", episode_limit=3)
    with pytest.raises(RuntimeError) as e:  # before any reset
        env.step({a: 0 for a in env.possible_agents})
    assert str(e.value) == "step() called on a finished episode (t = 0); call reset() first"
    env.reset()
    for _ in range(3):
        _, _, _, truncations, _ = env.step({a: 0 for a in env.agents})
    assert all(truncations.values()) and env.agents == []
    with pytest.raises(RuntimeError) as e:
        env.step({a: 0 for a in env.possible_agents})
    assert str(e.value) == "step() called on a finished episode (t = 3); call reset() first"
    with pytest.raises(RuntimeError, match=r"finished episode \(t = 3\)"):
        env.step({})
    env.reset()
    env.step({a: 0 for a in env.agents})
    assert env.t == 1


@pytest.mark.parametrize("cls", [areq.GapEnv, areq.EnvPool])
def test_unknown_scenario_key(cls):
    with pytest.raises(ValueError) as e:
        cls("default", n_agent=8)
    assert str(e.value) == (
        f"areq.{cls.__name__}(scenario='default'): unknown scenario key 'n_agent' (known keys: "
        + ", ".join(areq.scenario_keys()) + ")")


@pytest.mark.parametrize("cls", [areq.GapEnv, areq.EnvPool])
def test_unknown_scenario(cls):
    with pytest.raises(ValueError, match=r"unknown scenario 'defualt': not a file, and not one of "
                                         r"\[default, huge, large, small\]"):
        cls("defualt")
    with pytest.raises(ValueError, match=r"cannot open scenario file 'no/such.yaml'"):
        cls("no/such.yaml")


@pytest.mark.parametrize("overrides,message,error", [
    ({"n_agents": 0}, "n_agents = 0 is invalid: expected an integer >= 1", ValueError),
    ({"n_agents": "four"}, "n_agents = four is invalid: expected an integer", ValueError),
    ({"n_agents": True}, "n_agents = true is invalid: expected an integer", ValueError),
    ({"fov": 10}, "fov = 10 is invalid: expected an odd integer >= 3", ValueError),
    ({"density": [0.1, 0.2, 0.3]}, "density = [0.1, 0.2, 0.3] is invalid: expected a number or "
                                   "a list [min, max]", ValueError),
    ({"size": {"min": 3}}, "size = {'min': 3} (dict) is invalid: expected a number, a string, "
                           "a list or None", TypeError),
])
def test_bad_scenario_values(overrides, message, error):
    with pytest.raises(error) as e:
        areq.GapEnv("default", **overrides)
    assert str(e.value) == "areq.GapEnv(scenario='default'): " + message


def test_bad_reset_arguments(env):
    # Unknown options are ignored without a word, as PettingZoo's own environments do.
    plain = areq.GapEnv("default", seed=0)
    plain.reset()  # as the fixture did: the next reset plays episode 1 of seed 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        obs, _ = env.reset(options={"seed": 1})
    plain_obs, _ = plain.reset()
    for agent in obs:  # the same episode as a reset without options
        for key in obs[agent]:
            np.testing.assert_array_equal(obs[agent][key], plain_obs[agent][key])
    with pytest.raises(TypeError, match=r"options = \[1\] is invalid: expected a dict or None"):
        env.reset(options=[1])
    with pytest.raises(ValueError, match=r"seed = -3 is invalid"):
        env.reset(seed=-3)
    with pytest.raises(ValueError, match=r"options\['episode_seed'\] = 1.5 is invalid"):
        env.reset(options={"episode_seed": 1.5})


def test_record_before_reset():
    with pytest.raises(RuntimeError, match=r"record\(\): no episode has started; call reset\(\) first"):
        areq.GapEnv("default").record()
