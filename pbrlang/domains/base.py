"""The domain interface: what a simulator family gives the interpreter and synthesizer.

A *domain* is one task (paper §3: an MDP plus a DSL signature).  It publishes a
:class:`Signature` (object types, predicates, skills), makes a fresh
:class:`World` for a seed, and exposes its predicates and skills as plain
functions ``f(world, *objects)``.  Predicates return ``bool`` and must not change
the world; skills perform one or more simulator steps and return the reward of
the call.  Both depend on the world's state alone, and ``reset`` on the seed
alone, so that runs, copies and replays agree.  What a world must offer is
the :class:`World` protocol.

Domains are registered by id with a lazy ``"module:attr"`` entry point so that
no simulator is imported before a domain is made (``pbrlang fmt`` stays fast).
"""

from __future__ import annotations

import importlib
import warnings
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

from pbrlang.lang.signature import PredicateSig, Signature, SkillSig

__all__ = ["Domain", "World", "Signature", "PredicateSig", "SkillSig", "register", "alias", "make", "sim_steps",
           "can_copy"]


class World(Protocol):
    """One episode's mutable simulator state, as the interpreter and synthesizer see it.

    Required:

    - ``done``: True once the episode has ended (goal reached, crash, ...); every
      run stops there with status ``terminated``.
    - ``copy()``: an independent world in the same state, whose future is exactly the
      original's under the same skill calls.  The synthesizer resumes a child
      program's run from a copy of its parent's (EVAL, complete.py).  Not needed
      where the class sets ``copyable = False`` (below).

    Optional (read with :func:`sim_steps` and :func:`can_copy`):

    - ``sim_steps: int``: simulator steps taken since ``reset``, for worlds whose
      skills run a variable number of them (a closed-loop controller on a
      continuous simulator).  Without it every skill call counts as one step.
    - ``copyable = False`` (a class attribute) for worlds that cannot copy: the
      synthesizer then rebuilds a state by replaying the skill calls that reached
      it from ``Domain.reset(seed)`` — exact, because reset and skills are
      deterministic — at the cost of running them again.
    """

    done: bool
    """True once the episode has ended; the interpreter stops the program."""

    def copy(self) -> "World":
        """An independent copy of the state (see the class docstring)."""
        ...


def sim_steps(world: World, skill_calls: int) -> int:
    """Simulator steps ``world`` has taken since reset: its counter, else one per skill call."""
    n = getattr(world, "sim_steps", None)
    return skill_calls if n is None else n


def can_copy(world: World) -> bool:
    """Whether ``world.copy()`` may be used (else the synthesizer replays from reset)."""
    return getattr(world, "copyable", True)


Predicate = Callable[..., bool]
Skill = Callable[..., float]


class Domain(ABC):
    """A task: signature, initial-state distribution, predicates and skills."""

    id: str = ""
    """Registered id, e.g. ``karel-harvester``."""

    env_args: dict[str, Any] = {}
    """The settings :func:`make` was given (a worker process rebuilds the domain from id and these)."""

    signature: Signature
    """The DSL this task offers (paper eq. 7 for Karel, eq. 9 for MiniGrid)."""

    horizon: int = 1000
    """Default budget on skill calls per episode."""

    success_threshold: float = 1.0
    """An episode whose total reward reaches this counts as solved."""

    fork_safe: bool = True
    """Whether a process that made this domain may fork workers.  False for a domain
    that holds GL (rendering) or torch state: worker pools then start by forkserver."""

    @abstractmethod
    def reset(self, seed: int) -> World:
        """A fresh initial state for ``seed``; deterministic, independent of history."""

    @abstractmethod
    def predicate(self, name: str) -> Predicate:
        """The function ``f(world, *objects) -> bool`` for predicate ``name``."""

    @abstractmethod
    def skill(self, name: str) -> Skill:
        """The function ``f(world, *objects) -> reward`` for skill ``name``."""

    def abstraction(self) -> Callable[[World], int]:
        """alpha(sigma) as a bit vector over ``signature.ground_predicates()``."""
        probes = [
            (self.predicate(name), args) for name, args in self.signature.ground_predicates()
        ]

        def alpha(world: World) -> int:
            bits = 0
            for i, (f, args) in enumerate(probes):
                if f(world, *args):
                    bits |= 1 << i
            return bits

        return alpha

    def cycle_keys(self) -> tuple[Callable[[World], Any], Callable[[World], Any]] | None:
        """``(probe, state)`` for loop-cycle detection, or None (no detection).

        ``state(world)`` must capture everything the future of an episode depends on
        (equal states, equal futures); ``probe(world)`` is a cheap part of it, compared
        first.  The synthesizer uses them to skip the iterations of a loop that has
        returned to an earlier state without reward (it would spin to a budget).
        """
        return None

    observation_high: int = 255
    """A bound on the entries of :meth:`observation` (integers in 0..this)."""

    def observation(self, world: World) -> Any:
        """The domain's own state tensor, a fixed-shape numpy array of small non-negative
        integers (Karel: LEAPS's ``H x W x 16`` booleans; MiniGrid: its ``W x H x 3`` full-grid
        encoding with the agent drawn in): what a neural policy on raw states reads
        (:mod:`pbrlang.rl.env`).  The default is the world's own ``observation()``;
        NotImplementedError for a domain whose worlds have none."""
        own = getattr(world, "observation", None)
        if own is None:
            raise NotImplementedError(f"{self.id or type(self).__name__} has no raw observation")
        return own()

    def episode_extras(self, world: World) -> dict[str, float]:
        """Domain-specific numbers reported per episode (e.g. MiniGrid's raw reward)."""
        return {}

    def is_success(self, world: World, total_reward: float) -> bool:
        """Whether an episode counts as solved (default: reward reaches the threshold)."""
        return total_reward >= self.success_threshold - 1e-9

    def render_text(self, world: World) -> str:
        """A human-readable picture of the state."""
        raise NotImplementedError(f"{self.id} has no text rendering")

    def render_rgb(self, world: World) -> Any:
        """An ``H x W x 3`` uint8 array picturing the state."""
        raise NotImplementedError(f"{self.id} has no RGB rendering")

    def describe(self) -> str:
        """A paragraph on the task, for ``pbrlang envs --show``."""
        return (self.__doc__ or "").strip()


@dataclass(frozen=True)
class DomainSpec:
    """A registry entry: id, lazy entry point, default env args, one-line summary, group."""

    id: str
    entry_point: str
    kwargs: dict[str, Any] = field(default_factory=dict)
    summary: str = ""
    group: str = "task"
    """``task`` (a benchmark task of the paper), ``curriculum`` (a hand-written curriculum
    step) or ``validation`` (a world only validation checks run in); ``pbrlang envs`` groups by it."""
    gym_id: str = ""
    """The domain's Gymnasium id (``pbrlang/Karel-Maze-v0``), or empty for none."""
    gym_entry_point: str = ""
    """``"module:class"`` of its Gymnasium env, made with ``task=`` the domain id."""


@dataclass(frozen=True)
class Alias:
    """Another name of a registered domain with some env args, e.g. a simulator's stock id."""

    id: str
    domain: str
    env_args: dict[str, Any] = field(default_factory=dict)


class UnknownDomain(KeyError):
    """Raised for an id that is not registered."""


class BadEnvArg(ValueError):
    """Raised for an env arg the domain does not take or cannot parse."""


_REGISTRY: dict[str, DomainSpec] = {}
_ALIASES: dict[str, Alias] = {}
ENTRY_POINT_GROUP = "pbrlang.domains"
"""The entry-point group through which an installed package registers domains: each entry
point names a callable (called with no arguments) or a module whose import calls
:func:`register`."""

GROUPS = ("task", "curriculum", "validation")


def register(
    id: str,
    entry_point: str,
    summary: str = "",
    group: str = "task",
    gym_id: str = "",
    gym_entry_point: str = "",
    **kwargs: Any,
) -> None:
    """Register domain ``id``: ``entry_point`` is ``"module:callable"`` returning a Domain.

    ``kwargs`` are default env args; ``gym_id`` and ``gym_entry_point`` name the domain's
    Gymnasium env, registered with Gymnasium when it is imported (:mod:`pbrlang.gym_ids`).
    """
    if group not in GROUPS:
        raise ValueError(f"group {group!r} is not one of {', '.join(GROUPS)}")
    if ":" not in entry_point:
        raise ValueError(f"entry point {entry_point!r} is not of the form 'module:callable'")
    if bool(gym_id) != bool(gym_entry_point):
        raise ValueError("gym_id and gym_entry_point go together")
    _REGISTRY[id] = DomainSpec(id, entry_point, dict(kwargs), summary, group, gym_id, gym_entry_point)


def alias(id: str, domain: str, **env_args: Any) -> None:
    """Let ``id`` name domain ``domain`` made with ``env_args`` (``--env`` and task files accept it)."""
    _ALIASES[id] = Alias(id, domain, dict(env_args))


def registered() -> list[DomainSpec]:
    _load_builtin()
    return sorted(_REGISTRY.values(), key=lambda s: s.id)


def aliases() -> list[Alias]:
    """Every alias, gym ids of registered domains included, sorted by id."""
    _load_builtin()
    table = {s.gym_id: Alias(s.gym_id, s.id) for s in _REGISTRY.values() if s.gym_id}
    table.update(_ALIASES)
    return sorted(table.values(), key=lambda a: a.id)


def resolve(id: str) -> tuple[DomainSpec, dict[str, Any]]:
    """The spec and env args an id or alias stands for."""
    _load_builtin()
    if id in _REGISTRY:
        return _REGISTRY[id], {}
    for a in aliases():
        if a.id == id and a.domain in _REGISTRY:
            return _REGISTRY[a.domain], dict(a.env_args)
    raise UnknownDomain(id)


def spec(id: str) -> DomainSpec:
    """The registry entry of ``id`` (a domain id or an alias)."""
    return resolve(id)[0]


def close_matches(id: str, n: int = 5) -> list[str]:
    """Registered ids and aliases that look like ``id`` (for "did you mean")."""
    import difflib

    names = [s.id for s in registered()] + [a.id for a in aliases()]
    by_lower = {name.lower(): name for name in names}
    return [by_lower[m] for m in difflib.get_close_matches(id.lower(), list(by_lower), n=n, cutoff=0.5)]


def make(id: str, **env_args: Any) -> Domain:
    """Build the domain registered as ``id`` (or an alias); ``env_args`` override its defaults."""
    s, alias_args = resolve(id)
    clash = sorted(k for k, v in env_args.items() if k in alias_args and v != alias_args[k])
    if clash:
        fixed = ", ".join(f"{k}={alias_args[k]!r}" for k in clash)
        raise BadEnvArg(f"{id} fixes {fixed}; for other values use {s.id} with --env-arg")
    args = {**alias_args, **env_args}
    factory = _load(s.entry_point)
    domain = factory(**{**s.kwargs, **args})
    domain.id = s.id
    domain.env_args = args
    if not domain.fork_safe:
        _FORK_UNSAFE.add(s.id)
    return domain


_FORK_UNSAFE: set[str] = set()


def fork_unsafe_domains() -> frozenset[str]:
    """The ids of domains made in this process that forbid forking it (``fork_safe``)."""
    return frozenset(_FORK_UNSAFE)


def adopt(s: DomainSpec) -> None:
    """Register ``s`` unless its id is registered (a worker process rebuilding a domain
    that its parent registered at run time, e.g. from a user's module)."""
    _load_builtin()
    _REGISTRY.setdefault(s.id, s)


def _load(entry_point: str) -> Callable[..., Domain]:
    module_name, _, attr = entry_point.partition(":")
    obj: Any = importlib.import_module(module_name)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


_plugins_loaded = False
_plugins_busy = False
_plugins_done: set[str] = set()
"""The entry points already run (``name = value``)."""


def _load_builtin() -> None:
    # Registration modules are light: they import no simulator.
    from pbrlang.domains import registry, stock_ids  # noqa: F401

    global _plugins_loaded, _plugins_busy
    if not _plugins_loaded and not _plugins_busy:
        _plugins_busy = True  # a plugin's own lookups while it loads do not load plugins again
        try:
            _plugins_loaded = _load_plugins()
        finally:
            _plugins_busy = False


def _load_plugins() -> bool:
    """Run the ``pbrlang.domains`` entry points of installed packages; a broken one is
    named in a warning and skipped.  A plugin whose module is being imported right now
    (a user's ``import plugin`` that imports pbrlang, which looks up a domain) is left
    for a later lookup, once its module is whole; returns whether none was left."""
    import sys
    from importlib.metadata import entry_points

    complete = True
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        key = f"{ep.name} = {ep.value}"
        if key in _plugins_done:
            continue
        module = sys.modules.get(ep.module)
        if module is not None and getattr(getattr(module, "__spec__", None), "_initializing", False):
            complete = False
            continue
        _plugins_done.add(key)
        try:
            obj = ep.load()
            if callable(obj):
                obj()
        except Exception as e:  # a plugin's bug must not stop pbrlang
            warnings.warn_explicit(  # shown as "pbrlang:0: RuntimeWarning: domain plugin ..."
                f"domain plugin {ep.name!r} ({ep.value}) failed to load and is skipped: {type(e).__name__}: {e}",
                RuntimeWarning, filename="pbrlang", lineno=0, module=__name__,
            )
