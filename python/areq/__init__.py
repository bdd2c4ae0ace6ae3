"""areq: the GAP multi-agent environment from Python (DESIGN §2 environment, §7 Python).

``areq.GapEnv`` is one environment with PettingZoo's parallel API (dicts keyed by agent name);
``areq.EnvPool`` steps B environments in C++ worker threads and returns NumPy views on its own
buffers. Both wrap the C++ library through the extension ``areq._core``: the rules, the checks and
the error messages are the C++ ones. See docs/python.md.
"""

import json
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _core

__all__ = [
    "Box",
    "Discrete",
    "EnvPool",
    "GapEnv",
    "derive_seed",
    "find_scenario",
    "load_records",
    "save_records",
    "scenario_keys",
]

derive_seed = _core.derive_seed

# Scenario files shipped inside an installed package (`cmake --install`); absent in the build tree,
# where the source tree's configs/ (compiled into _core) is found instead.
_PACKAGED_CONFIG_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs")


# ---- spaces: plain descriptions, no dependency on gymnasium ------------------------------------


@dataclass(frozen=True)
class Box:
    """An array of `shape` and `dtype` with every value in [low, high]."""

    shape: Tuple[int, ...]
    dtype: np.dtype
    low: float
    high: float

    def contains(self, x) -> bool:
        x = np.asarray(x)
        return (
            x.shape == self.shape
            and x.dtype == self.dtype
            and bool(np.all(x >= self.low))
            and bool(np.all(x <= self.high))
        )


@dataclass(frozen=True)
class Discrete:
    """An integer in [0, n)."""

    n: int
    dtype: np.dtype = np.dtype(np.int32)
    shape: Tuple[int, ...] = ()

    def contains(self, x) -> bool:
        return isinstance(x, (int, np.integer)) and not isinstance(x, bool) and 0 <= x < self.n

    def sample(self, rng: Optional[np.random.Generator] = None) -> int:
        rng = rng if rng is not None else np.random.default_rng()
        return int(rng.integers(self.n))


def _observation_space(spec: Dict[str, Any]) -> Dict[str, Box]:
    f, k = spec["fov"], spec["max_local_goals"]
    f32 = np.dtype(np.float32)
    # Euclidean distances and offsets over the diagonal, and counts / n_goals, lie in [-1, 1];
    # view radii and maze path lengths can exceed 1.
    bounded = spec["goal_dist_unit"] == "diagonal" and spec["goal_dist_metric"] == "euclidean"
    return {
        "local_map": Box((2, f, f), f32, 0.0, 1.0),
        "local_goals": Box((k, 2), f32, -1.0, 1.0),
        "local_goals_count": Box((), np.dtype(np.int32), 0, k),
        "goal_dist": Box((spec["goal_dist_size"],), f32, -1.0, 1.0 if bounded else np.inf),
    }


def _state_space(spec: Dict[str, Any]) -> Box:
    return Box((spec["state_size"],), np.dtype(np.float32), -1.0, 1.0)


# ---- scenarios ------------------------------------------------------------------------------


def scenario_keys() -> List[str]:
    """The keyword overrides GapEnv and EnvPool accept (the scenario YAML keys)."""
    return list(_core.scenario_keys())


def find_scenario(name_or_path: str) -> str:
    """The YAML file a scenario name stands for.

    A path (it contains '/' or ends in .yaml/.yml) is returned as it is. A name is looked up as
    `scenarios/NAME.yaml` in $AREQ_CONFIG_DIR, ./configs, the installed package's configs/, then
    the source tree's configs/. An unknown name raises ValueError listing the known ones.
    """
    if _core.is_config_path(name_or_path):
        return name_or_path
    dirs = list(_core.config_dirs())
    if os.path.isdir(_PACKAGED_CONFIG_DIR):
        # Before the compiled-in source tree (the last entry when it is set): the installed
        # package's own copy matches its code.
        n_user = 1 + (1 if os.environ.get("AREQ_CONFIG_DIR") else 0)
        dirs.insert(n_user, _PACKAGED_CONFIG_DIR)
    for d in dirs:
        path = os.path.join(d, "scenarios", name_or_path + ".yaml")
        if os.path.isfile(path):
            return path
    _core.scenario_yaml(name_or_path, {}, "")  # raises the C++ "unknown scenario" error
    raise AssertionError("unreachable")


def _check_seed(seed, what: str) -> int:
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and 0 <= seed < 2**64:
        return int(seed)
    raise ValueError(f"{what} = {seed!r} is invalid: expected an integer in [0, 2**64)")


def _source(cls: str, scenario: str) -> str:
    return f"areq.{cls}(scenario={scenario!r})"


# ---- one environment, PettingZoo parallel API -----------------------------------------------


class GapEnv:
    """One GAP environment with PettingZoo's parallel API.

    ``GapEnv(scenario="default", seed=0, **overrides)``: `scenario` is a name (configs/scenarios/)
    or a YAML file; keyword overrides set scenario keys (``n_agents=8, size=[10, 16]``) as
    ``--set`` does on the command line. Episode e after seeding with s (the constructor, or
    ``reset(seed=s)``) uses the episode seed ``derive_seed(s, 0, e)``: it is episode e of
    ``areq rollout --seed s`` and of env 0 of ``EnvPool(..., seed=s)``.

    Observations, rewards and the state are fresh NumPy arrays owned by the caller.
    """

    metadata = {"name": "areq_gap_v0", "render_modes": ["ansi"]}
    render_mode = "ansi"

    def __init__(self, scenario: str = "default", seed: int = 0, **overrides):
        self._core = _core.GapEnv(
            find_scenario(scenario), overrides, _source("GapEnv", scenario)
        )
        self.spec = self._core.spec
        n = self.spec["n_agents"]
        self.possible_agents = [f"agent_{i}" for i in range(n)]
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.agents: List[str] = []
        self._seed = _check_seed(seed, "seed")
        self._episode = 0
        self._obs_space = _observation_space(self.spec)
        self._action_space = Discrete(self.spec["n_actions"])
        self.state_space = _state_space(self.spec)
        self._actions = np.zeros(n, dtype=np.int32)

    @property
    def num_agents(self) -> int:
        return len(self.agents)

    @property
    def max_num_agents(self) -> int:
        return len(self.possible_agents)

    def observation_space(self, agent: str) -> Dict[str, Box]:
        self._agent_index(agent)
        return self._obs_space

    def action_space(self, agent: str) -> Discrete:
        self._agent_index(agent)
        return self._action_space

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        """Starts the next episode; returns (observations, infos).

        ``seed`` restarts the episode sequence at episode 0 of that seed. ``options`` may hold
        ``{"episode_seed": x}`` to play exactly the episode of seed x (e.g. env j, episode e of a
        pool: ``derive_seed(pool_seed, j, e)``); it leaves the sequence where it was.
        """
        options = dict(options or {})
        episode_seed = options.pop("episode_seed", None)
        if options:
            raise ValueError(
                f"reset(): unknown options {sorted(options)}: expected only 'episode_seed'"
            )
        if seed is not None:
            self._seed = _check_seed(seed, "seed")
            self._episode = 0
        if episode_seed is None:
            episode_seed = derive_seed(self._seed, 0, self._episode)
            self._episode += 1
        self._core.reset(_check_seed(episode_seed, "options['episode_seed']"))
        self.agents = list(self.possible_agents)
        return self._observations(), {a: {} for a in self.agents}

    def step(self, actions: Dict[str, int]):
        """One joint step; returns (observations, rewards, terminations, truncations, infos).

        ``actions`` maps every agent of ``self.agents`` to an integer in [0, 5) (0 stay, 1 up,
        2 down, 3 left, 4 right). When the episode ends, ``self.agents`` becomes empty; stepping
        again before ``reset()`` is an error.
        """
        if self._core.done:
            self._core.step(self._actions)  # raises the C++ "finished episode" error
        if not isinstance(actions, dict):
            raise TypeError(
                f"actions must be a dict {{agent: action}}, got {type(actions).__name__}"
            )
        unknown = [a for a in actions if a not in self._index]
        if unknown:
            raise ValueError(
                f"actions name unknown agents {unknown}: expected {self.possible_agents}"
            )
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"actions are missing for agents {missing}: one action per agent")
        for agent, a in actions.items():
            if not isinstance(a, (int, np.integer)) or isinstance(a, (bool, np.bool_)):
                raise TypeError(
                    f"action of {agent} is {a!r} ({type(a).__name__}): expected an integer in "
                    f"[0, {self.spec['n_actions']})"
                )
            if not -(2**31) <= a < 2**31:  # would not fit the C++ int32
                raise ValueError(
                    f"action of agent {self._index[agent]} is {a}, expected an integer in "
                    f"[0, {self.spec['n_actions']})"
                )
            self._actions[self._index[agent]] = a
        reward, terminated, truncated, goals, collisions = self._core.step(self._actions)
        agents = self.agents
        collided = set(self._core.last_collisions)
        infos = {
            a: {
                "collided": self._index[a] in collided,
                "goals_collected": goals,
                "collisions": collisions,
            }
            for a in agents
        }
        rewards = {a: float(reward) for a in agents}
        terminations = {a: bool(terminated) for a in agents}
        truncations = {a: bool(truncated) for a in agents}
        observations = self._observations()
        if terminated or truncated:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """The centralized state [s_geodesic (n*g), s_map (n*3*fov*fov)], float32."""
        return self._core.state()

    def render(self) -> str:
        """The grid as text: '#' wall, '.' free, '*' goal, agents 0-9, a-z, A-Z."""
        return self._core.render()

    def record(self) -> Dict[str, Any]:
        """The current (or last) episode as an episode record (DESIGN §2)."""
        return json.loads(self._core.record_json())

    def close(self) -> None:
        pass

    @property
    def t(self) -> int:
        return self._core.t

    @property
    def episode_seed(self) -> int:
        return self._core.episode_seed

    def _agent_index(self, agent: str) -> int:
        if agent not in self._index:
            raise KeyError(f"unknown agent {agent!r}: expected one of {self.possible_agents}")
        return self._index[agent]

    def _observations(self) -> Dict[str, Dict[str, np.ndarray]]:
        obs = self._core.observations()
        return {
            a: {key: value[i] for key, value in obs.items()}
            for i, a in enumerate(self.possible_agents)
        }


# ---- B environments in C++ threads ----------------------------------------------------------


class EnvPool:
    """B GAP environments stepped together by C++ worker threads (DESIGN §2 EnvPool).

    ``EnvPool(scenario="default", num_envs=64, num_threads=1, seed=0, **overrides)``. Env j plays
    the episodes ``derive_seed(seed, j, 0), derive_seed(seed, j, 1), ...`` whatever num_threads.

    ``reset()`` -> (obs, info) and ``step(actions)`` -> (obs, reward, terminated, truncated,
    info): ``obs`` holds ``local_map`` (B, n, 2, fov, fov), ``local_goals`` (B, n, K, 2),
    ``local_goals_count`` (B, n) and ``goal_dist`` (B, n, 8); ``reward`` (B,) float32,
    ``terminated`` and ``truncated`` (B,) bool; ``info`` holds ``state`` (B, state_size) and
    ``is_first``, ``episode_step``, ``goals_collected``, ``collisions``, ``episode_index`` (B,).

    Every array is a read-only view on the pool's own buffers: the same arrays each call, whose
    contents the next ``reset()``/``step()`` overwrites. Pass ``copy=True`` for fresh arrays.

    Auto-reset: the step that ends an episode returns its final observation with its reward and
    flags; on the next step that env ignores its actions and starts its next episode, returning
    the first observation with reward 0, both flags False and ``is_first`` True.
    """

    def __init__(
        self,
        scenario: str = "default",
        num_envs: int = 64,
        num_threads: int = 1,
        seed: int = 0,
        **overrides,
    ):
        self._core = _core.EnvPool(
            find_scenario(scenario),
            num_envs,
            num_threads,
            _check_seed(seed, "seed"),
            overrides,
            _source("EnvPool", scenario),
        )
        self.spec = self._core.spec
        self.num_envs = self._core.num_envs
        self.num_threads = self._core.num_threads
        self.seed = self._core.seed
        self.n_agents = self.spec["n_agents"]
        self.single_observation_space = _observation_space(self.spec)
        self.single_action_space = Discrete(self.spec["n_actions"])
        self.state_space = _state_space(self.spec)

    def reset(self, copy: bool = False):
        """Starts the next episode in every env; returns (obs, info)."""
        return self._core.reset(copy)

    def step(self, actions, active=None, copy: bool = False):
        """One step of every env; `actions` is an integer array (num_envs, n_agents).

        int32 C-contiguous actions are read in place; other integer types are converted. With
        `active` (bool, (num_envs,)), envs whose flag is False are neither stepped nor reset and
        keep their rows.
        """
        return self._core.step(actions, active, copy)

    def state(self, copy: bool = False) -> np.ndarray:
        """The state view (num_envs, state_size) of the last call."""
        return self._core.state(copy)

    def render(self, env: int = 0) -> str:
        return self._core.render(env)


# ---- episode records ------------------------------------------------------------------------


def load_records(path: str) -> List[Dict[str, Any]]:
    """Every episode record of a .jsonl file (DESIGN §2), checked by the C++ parser: a malformed
    line raises ValueError naming the file and the line."""
    return [json.loads(line) for line in _core.load_records_json(os.fspath(path))]


def save_records(path: str, records: List[Dict[str, Any]]) -> None:
    """Writes episode records as a .jsonl file the C++ tools and the viewer read. Every record
    is checked first; the file appears only when complete (written to PATH.tmp, renamed)."""
    _core.save_records_json(os.fspath(path), [json.dumps(r) for r in records])
