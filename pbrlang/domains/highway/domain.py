"""The highway domain: highway-env's ``highway-v0`` / ``highway-fast-v0`` as a pbrlang Domain.

highway-env is imported here, when a domain is made, never at registration
(``pbrlang fmt`` and ``pbrlang envs`` stay light and work without it).
"""

from __future__ import annotations

import copy
import inspect
import math
import os
import tempfile
from dataclasses import dataclass
from typing import Any, Callable

from pbrlang.domains.base import BadEnvArg, Domain
from pbrlang.domains.highway import dsl
from pbrlang.domains.highway.world import HighwayWorld

INSTALL = "pip install 'pbrlang[highway]'"
HORIZON = 50
"""Policy steps (skill calls) per episode, as in the paper."""


@dataclass(frozen=True)
class Arg:
    """An env arg: its highway-env config key, its type and its bounds (inclusive)."""

    key: str
    kind: type
    low: float
    high: float

    def parse(self, name: str, value: Any):
        if self.kind is str:
            if value not in REWARDS:
                raise BadEnvArg(f"env arg {name}={value!r} must be one of: {', '.join(REWARDS)}")
            return value
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if self.kind is int and not isinstance(value, int):
            ok = False
        if not ok:
            raise BadEnvArg(f"env arg {name}={value!r} must be {'an integer' if self.kind is int else 'a number'}")
        if not (math.isfinite(value) and self.low <= value <= self.high):
            raise BadEnvArg(f"env arg {name}={value!r} is out of range: {name} takes {self.low:g}..{self.high:g}")
        return self.kind(value)


REWARDS = ("rightmost", "highway-env")
"""The two readings of the paper's reward (docs/domains/highway.md#episode-and-reward):
``rightmost``, its text's (1 a step in the right-most lane at the top speed set-point),
and ``highway-env``, highway-env's own reward terms unnormalized (right-lane 0.1 scaled by
the lane, speed 0.4 scaled over 20..30 m/s, -1 on a collision), which its Table 3
numbers fit."""

ARGS = {  # docs/domains/highway.md says what each means
    "lanes": Arg("lanes_count", int, 1, 10),
    "vehicles": Arg("vehicles_count", int, 0, 200),
    "density": Arg("vehicles_density", float, 0.1, 10.0),
    "ttc": Arg("", float, 0.1, 60.0),
    "margin": Arg("", float, 0.0, 100.0),
    "step_reward": Arg("", float, 0.001, 1.0),
    "reward": Arg("", str, 0, 0),
}
STOCK = {"highway": "highway-v0", "highway-fast": "highway-fast-v0"}


class Highway(Domain):
    """highway-env: drive fast in the right-most lane without crashing (paper §5.3).
    Reward 1 per policy step with the target lane the right-most one and the speed
    set-point the top one (30 m/s), or with reward=highway-env highway-env's own
    reward terms; a collision ends the episode. Each skill is one
    of highway-env's meta-actions, one policy step (1 s) of its controllers.
    A clearance predicate holds when no car in that lane has a time-to-collision
    with the ego car under the ttc threshold (docs/domains/highway.md)."""

    signature = dsl.HIGHWAY_SIGNATURE
    horizon = HORIZON
    CACHE = 64
    """Initial worlds kept (seed -> world); a reset copies one."""

    def __init__(self, stock: str = "highway-v0", **env_args: Any):
        unknown = sorted(set(env_args) - set(ARGS))
        if unknown:
            raise BadEnvArg(f"unknown env arg {unknown[0]!r}; highway takes: {', '.join(ARGS)}")
        values = {k: ARGS[k].parse(k, v) for k, v in env_args.items()}
        self.ttc = values.pop("ttc", 3.0)
        self.margin = values.pop("margin", 5.0)
        self.step_reward = values.pop("step_reward", 1.0)
        """What a rewarded step earns (``rightmost``) or the factor on highway-env's reward:
        1.0, or 1/50 for a search whose threshold (at most 1) is a fraction of the horizon's
        reward (tasks/highway/highway.toml)."""
        self.reward = values.pop("reward", "rightmost")
        self.config = {ARGS[k].key: v for k, v in values.items()}
        if self.reward == "highway-env":
            self.config["normalize_reward"] = False
        self._env = _make_env(stock, self.config)
        self._starts: dict[int, HighwayWorld] = {}

    def reset(self, seed: int) -> HighwayWorld:
        start = self._starts.get(seed)
        if start is None:
            env = self._env
            env.reset(seed=seed)
            _speed_up(env)
            if len(self._starts) >= self.CACHE:
                self._starts.pop(next(iter(self._starts)))
            start = self._starts[seed] = HighwayWorld(copy.deepcopy(env), self.ttc, self.margin, self.step_reward,
                                                          self.reward == "highway-env")
        return start.copy()

    def predicate(self, name: str) -> Callable[..., bool]:
        return dsl.PREDICATES[name]

    def skill(self, name: str) -> Callable[..., float]:
        return dsl.SKILLS[name]

    observation_high = 254

    def episode_extras(self, world: HighwayWorld) -> dict[str, float]:
        return {"crashed": float(world.crashed), "rightmost_top_steps": float(world.rightmost_top)}

    def is_success(self, world: HighwayWorld, total_reward: float) -> bool:
        """No crash (there is no goal: the reward is the measure)."""
        return not world.crashed

    def render_rgb(self, world: HighwayWorld):
        _quiet_sdl()
        env = world.env
        env.render_mode = "rgb_array"
        return env.render()

    def describe(self) -> str:
        cfg = self._env.config
        return (f"{inspect.cleandoc(self.__doc__ or '')}\n"
                f"{cfg['lanes_count']} lanes, {cfg['vehicles_count']} other vehicles, density "
                f"{cfg['vehicles_density']}, ttc {self.ttc} s, margin {self.margin} m, {cfg['simulation_frequency']} simulation frames "
                f"per policy step, reward {self.reward}.")


def _make_env(stock: str, config: dict):
    try:
        import gymnasium
        import highway_env  # noqa: F401  (registers highway-env's ids)
    except ModuleNotFoundError as e:
        raise ModuleNotFoundError(f"the highway domains need highway-env ({INSTALL})", name=e.name) from None
    return gymnasium.make(stock, config=config).unwrapped


def _speed_up(env) -> None:
    """Swap in the exact, faster neighbour search (:mod:`.fastroad`)."""
    from pbrlang.domains.highway.fastroad import FastRoad

    env.road.__class__ = FastRoad


def highway(**env_args: Any) -> Highway:
    """``highway``: highway-env's ``highway-v0`` settings (4 lanes, 50 vehicles, 15 frames a step)."""
    return Highway("highway-v0", **env_args)


def highway_fast(**env_args: Any) -> Highway:
    """``highway-fast``: ``highway-fast-v0`` (3 lanes, 20 vehicles, 5 frames a step, only the
    ego car's collisions checked)."""
    return Highway("highway-fast-v0", **env_args)


def _quiet_sdl() -> None:
    """highway-env renders with pygame, whose SDL prints an error line when the session has
    no ``XDG_RUNTIME_DIR`` (a server, CI, a container): give it one of the user's own, off
    screen and silent.  (Not ``SDL_VIDEODRIVER=dummy``: highway-env then draws nothing.)"""
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    if not os.environ.get("XDG_RUNTIME_DIR"):
        runtime = os.path.join(tempfile.gettempdir(), f"pbrlang-sdl-{os.getuid()}")
        os.makedirs(runtime, mode=0o700, exist_ok=True)
        os.environ["XDG_RUNTIME_DIR"] = runtime
