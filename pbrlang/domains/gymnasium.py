"""A Gymnasium environment plus predicate and skill functions over it, as a pbrlang domain.

:class:`GymnasiumDomain` turns an existing env into a :class:`~pbrlang.domains.base.Domain`
without writing a simulator wrapper: the user writes the DSL (paper §3) as plain
functions of a :class:`GymWorld` and declares the object types their parameters range
over; the signature is read off the functions.  ``reset(seed)`` is
``env.reset(seed=seed)``, a skill calls :meth:`GymWorld.step` as often as it needs, and
reward and ``done`` (terminated or truncated) come from the env's ``step``.  See
docs/domains/writing-a-domain.md for a worked example.
"""

from __future__ import annotations

import copy
import inspect
from typing import Any, Callable, Hashable, Iterable, Mapping

import numpy as np

from pbrlang.domains.base import Domain, PredicateSig, Signature, SkillSig

__all__ = ["GymWorld", "GymnasiumDomain"]


class GymWorld:
    """One episode: the env, its last observation and info, and the episode's counters."""

    __slots__ = ("env", "obs", "info", "done", "terminated", "truncated", "steps", "_domain")

    def __init__(self, env: Any, obs: Any, info: dict, domain: "GymnasiumDomain") -> None:
        self.env = env
        self.obs = obs
        self.info = info
        self.done = False
        self.terminated = False
        self.truncated = False
        self.steps = 0
        """Simulator steps taken this episode."""
        self._domain = domain

    def step(self, action: Any) -> float:
        """One ``env.step(action)``; returns its reward (0 once the episode is over)."""
        if self.done:
            return 0.0
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.obs, self.info, self.steps = obs, info, self.steps + 1
        self.terminated, self.truncated = bool(terminated), bool(truncated)
        self.done = self.terminated or self.truncated
        return float(reward)

    def copy(self) -> "GymWorld":
        """An independent world: the env copied by the domain's ``copy_env``."""
        new = object.__new__(GymWorld)
        new.env = self._domain.copy_env(self.env)
        new.obs, new.info = copy.deepcopy(self.obs), dict(self.info)
        new.done, new.terminated, new.truncated = self.done, self.terminated, self.truncated
        new.steps, new._domain = self.steps, self._domain
        return new

    def snapshot(self) -> Hashable:
        """The domain's ``state`` of this world (equal snapshots, equal states)."""
        return self._domain.state(self)


def _observation_key(world: GymWorld) -> Hashable:
    """The default state: the last observation and the episode flags."""
    obs = world.obs
    if isinstance(obs, np.ndarray):
        obs = (obs.dtype.str, obs.shape, obs.tobytes())
    elif isinstance(obs, dict):
        obs = tuple(sorted((k, repr(v)) for k, v in obs.items()))
    elif not isinstance(obs, Hashable):
        obs = repr(obs)
    return (obs, world.done, world.steps)


class GymnasiumDomain(Domain):
    """A Gymnasium env with user predicates and skills (see the module docstring).

    ``env`` is a Gymnasium id (made with ``gymnasium.make(env, **env_kwargs)``) or a
    callable returning an env (called with ``**env_kwargs``).  ``predicates`` and
    ``skills`` are functions ``f(world, *objects)`` -- a sequence (named by ``__name__``)
    or a mapping from name to function; each parameter after the world is annotated
    with the name of a type in ``types`` (``{"Tile": ("hole", "goal")}``).  A predicate
    returns a bool; a skill steps the env through ``world.step(action)`` and returns
    the reward of the call.

    ``copy_env`` copies an env for :meth:`GymWorld.copy` (default ``copy.deepcopy``);
    give a faster one where most of the env is never written.  ``state`` maps a world to
    a hashable value that captures everything its future depends on; given, it also
    turns on the synthesizer's loop-cycle detection (:meth:`Domain.cycle_keys`); the
    default, the last observation with the flags, only serves comparisons.  ``horizon``
    defaults to the env's ``max_episode_steps`` (or 1000).
    """

    def __init__(
        self,
        env: str | Callable[..., Any],
        *,
        predicates: Iterable[Callable[..., bool]] | Mapping[str, Callable[..., bool]],
        skills: Iterable[Callable[..., float]] | Mapping[str, Callable[..., float]],
        types: Mapping[str, Iterable[str]] | None = None,
        env_kwargs: Mapping[str, Any] | None = None,
        horizon: int | None = None,
        success_threshold: float = 1.0,
        copy_env: Callable[[Any], Any] | None = None,
        state: Callable[[GymWorld], Hashable] | None = None,
        doc: str = "",
    ) -> None:
        self.types = {name: tuple(objects) for name, objects in (types or {}).items()}
        self._predicates = _named(predicates, "predicate")
        self._skills = _named(skills, "skill")
        clash = set(self._predicates) & set(self._skills)
        if clash:
            raise ValueError(f"{', '.join(sorted(clash))} is both a predicate and a skill")
        self.signature = Signature(
            types=tuple(self.types.items()),
            predicates=tuple(PredicateSig(n, self._params(n, f)) for n, f in self._predicates.items()),
            skills=tuple(SkillSig(n, self._params(n, f)) for n, f in self._skills.items()),
        )
        self.env_kwargs = dict(env_kwargs or {})
        if isinstance(env, str):
            import gymnasium

            self._env = gymnasium.make(env, **self.env_kwargs)
        else:
            self._env = env(**self.env_kwargs)
        spec = getattr(self._env, "spec", None)
        steps = getattr(spec, "max_episode_steps", None)
        self.horizon = horizon if horizon is not None else steps or 1000
        self.success_threshold = success_threshold
        self.copy_env = copy_env or copy.deepcopy
        self._state = state
        self.state = state or _observation_key
        self.doc = doc
        self._starts: dict[int, GymWorld] = {}

    def _params(self, name: str, f: Callable[..., Any]) -> tuple[str, ...]:
        params = list(inspect.signature(f).parameters.values())
        if not params:
            raise ValueError(f"{name} takes no world parameter; write it as {name}(world, ...)")
        out = []
        for p in params[1:]:
            t = p.annotation
            if isinstance(t, type):
                t = t.__name__
            elif isinstance(t, str):
                t = t.strip("'\"")  # a quoted name under ``from __future__ import annotations``
            if t is inspect.Parameter.empty or t not in self.types:
                known = ", ".join(self.types) or "none declared"
                raise ValueError(f"parameter {p.name!r} of {name} must be annotated with an object type "
                                 f"(types: {known})")
            out.append(t)
        return tuple(out)

    CACHE = 1024
    """Initial states kept (seed -> world); a reset copies one."""

    def reset(self, seed: int) -> GymWorld:
        start = self._starts.get(seed)
        if start is None:
            obs, info = self._env.reset(seed=seed)
            start = GymWorld(self.copy_env(self._env), obs, info, self)
            if len(self._starts) >= self.CACHE:
                self._starts.pop(next(iter(self._starts)))
            self._starts[seed] = start
        return start.copy()

    def predicate(self, name: str) -> Callable[..., bool]:
        return self._predicates[name]

    def skill(self, name: str) -> Callable[..., float]:
        return self._skills[name]

    def cycle_keys(self):
        if self._state is None:
            return None
        return self._state, self._state

    def render_text(self, world: GymWorld) -> str:
        if getattr(world.env, "render_mode", None) != "ansi":
            raise NotImplementedError(f"{self.id}: make the env with render_mode='ansi' for text")
        return world.env.render()

    def render_rgb(self, world: GymWorld) -> Any:
        if getattr(world.env, "render_mode", None) != "rgb_array":
            raise NotImplementedError(f"{self.id}: make the env with render_mode='rgb_array' for pictures")
        return world.env.render()

    def describe(self) -> str:
        return self.doc.strip() or super().describe()


def _named(functions, kind: str) -> dict[str, Callable[..., Any]]:
    if isinstance(functions, Mapping):
        return dict(functions)
    out: dict[str, Callable[..., Any]] = {}
    for f in functions:
        name = getattr(f, "__name__", "")
        if not name.isidentifier():
            raise ValueError(f"a {kind} needs a name: pass a mapping from name to function for {f!r}")
        out[name] = f
    return out
