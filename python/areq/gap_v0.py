"""The GAP environment as a PettingZoo environment module (DESIGN §7; docs/python.md
"PettingZoo"), in the layout of PettingZoo's own modules (``pettingzoo.butterfly.pistonball_v6``):
``parallel_env(**kwargs)`` builds an ``areq.GapEnv``, ``env(**kwargs)`` the same environment
through PettingZoo's ``parallel_to_aec`` (agent-by-agent turns), and both take PettingZoo's
``max_cycles`` as another name for the scenario key ``episode_limit``. ``env()`` needs
pettingzoo; ``parallel_env()`` does not."""

from typing import Optional

from . import GapEnv


def parallel_env(scenario: str = "default", max_cycles: Optional[int] = None, **kwargs) -> GapEnv:
    """``areq.GapEnv(scenario, **kwargs)``, with ``max_cycles`` setting ``episode_limit``."""
    if max_cycles is not None:
        if "episode_limit" in kwargs:
            raise ValueError(
                f"max_cycles = {max_cycles!r} and episode_limit = {kwargs['episode_limit']!r}: "
                "give one of them (max_cycles is PettingZoo's name for episode_limit)"
            )
        kwargs["episode_limit"] = max_cycles
    return GapEnv(scenario, **kwargs)


def env(scenario: str = "default", max_cycles: Optional[int] = None, **kwargs):
    """The AEC form: ``pettingzoo.utils.parallel_to_aec(parallel_env(...))``."""
    try:
        from pettingzoo.utils.conversions import parallel_to_aec
    except ImportError as e:
        raise ImportError(
            "areq.gap_v0.env() needs pettingzoo (scripts/setup.sh installs it into .venv); "
            "parallel_env() works without it"
        ) from e
    return parallel_to_aec(parallel_env(scenario, max_cycles, **kwargs))


raw_env = GapEnv
