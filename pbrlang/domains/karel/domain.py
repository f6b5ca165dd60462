"""The Karel domain: the DSL's signature and :class:`KarelTask`, the base of every task.

A task is a world subclass of :class:`~pbrlang.domains.karel.world.KarelWorld`
that keeps the task's score incrementally through the world's hooks
(``_on_enter``, ``_on_pick``, ``_on_put``; the reward of a step is the change of
the score, so an episode's total reward is its final score and 1.0 means
solved) and a :class:`KarelTask` subclass that sets ``world_cls``, its defaults
and ``_generate(rng)``, which draws an initial state.  The base class parses the
env args, caches initial states per seed and exposes the world's predicates and
skills as plain functions, so the interpreter calls them with no wrapper.
"""

from __future__ import annotations

import random
from typing import Any, Callable, ClassVar

from pbrlang.domains.base import BadEnvArg, Domain, PredicateSig, Signature, SkillSig
from pbrlang.domains.karel.args import blocked_arg, grid_size, int_arg
from pbrlang.domains.karel.world import KarelWorld

KAREL_SIGNATURE = Signature(
    types=(("Marker", ("marker",)),),
    predicates=(
        PredicateSig("frontIsClear"),
        PredicateSig("leftIsClear"),
        PredicateSig("rightIsClear"),
        PredicateSig("present", ("Marker",)),
    ),
    skills=(
        SkillSig("move"),
        SkillSig("turnLeft"),
        SkillSig("turnRight"),
        SkillSig("pickUp", ("Marker",)),
        SkillSig("put", ("Marker",)),
    ),
)
"""Paper eq. 7: predicates frontIsClear, leftIsClear, rightIsClear, present(marker);
skills move, turnLeft, turnRight, pickUp(marker), put(marker)."""

ALL_CELLS = b"\x01"
"""A hook mask (``hot``/``mhot`` of :meth:`KarelTask._new_world`) that flags every cell."""


def _probe(world: KarelWorld) -> int:
    return world.pos * 4 + world.dir


class KarelTask(Domain):
    """Base class of the Karel tasks: env-arg parsing, reset, predicates and skills."""

    signature = KAREL_SIGNATURE
    world_cls: ClassVar[type[KarelWorld]] = KarelWorld
    gym_name: ClassVar[str] = ""
    default_height: ClassVar[int] = 12
    default_width: ClassVar[int] = 12
    min_size: ClassVar[int] = 4
    fixed_layout: ClassVar[bool] = False
    extra_args: ClassVar[dict[str, tuple[Any, Callable[[Any], Any]]]] = {}
    COMMON_ARGS: ClassVar[tuple[str, ...]] = ("size", "height", "width", "blocked_move", "horizon")

    def __init__(self, **env_args: Any) -> None:
        allowed = self.COMMON_ARGS + tuple(self.extra_args)
        unknown = sorted(set(env_args) - set(allowed))
        if unknown:
            raise BadEnvArg(
                f"{self.id or type(self).__name__} takes no env arg {', '.join(unknown)}; "
                f"allowed: {', '.join(allowed)}"
            )
        h, w = grid_size(
            env_args,
            self.min_size,
            (self.default_height, self.default_width),
            self.fixed_layout,
            self.id or type(self).__name__,
        )
        self.height, self.width = h, w
        self.blocked_move = blocked_arg(env_args.get("blocked_move", "noop"))
        for name, (default, parse) in self.extra_args.items():
            setattr(self, name, parse(env_args[name]) if name in env_args else default)
        if "horizon" in env_args:
            self.horizon = int_arg("horizon")(env_args["horizon"])
        else:
            self.horizon = self.default_horizon(h, w)
        self._cache: dict[Any, KarelWorld] = {}
        self._cache_limit = max(16, min(4096, self.CACHE_CELLS // (h * w)))

    @classmethod
    def default_horizon(cls, height: int, width: int) -> int:
        return 10 * max(height, width)

    # -- Domain interface -------------------------------------------------------
    CACHE_CELLS: ClassVar[int] = 4_000_000
    """Initial states kept per domain, counted in grid cells (at most 4096 states)."""

    def reset(self, seed: int) -> KarelWorld:
        """A fresh initial state for ``seed`` from this task's own ``random.Random(seed)``.

        Initial states are cached per seed (a private template), so a repeated
        seed costs one ``copy()``; the result never depends on earlier calls.
        """
        cache = self._cache
        template = cache.get(seed)
        if template is None:
            template = self._generate(random.Random(seed))
            if len(cache) >= self._cache_limit:
                del cache[next(iter(cache))]
            cache[seed] = template
        return template.copy()

    def _generate(self, rng: random.Random) -> KarelWorld:  # pragma: no cover - abstract
        raise NotImplementedError

    def predicate(self, name: str) -> Callable[..., bool]:
        if name not in KarelWorld.PREDICATE_NAMES:
            raise KeyError(name)
        return getattr(self.world_cls, name)

    def skill(self, name: str) -> Callable[..., float]:
        if name not in KarelWorld.SKILL_NAMES:
            raise KeyError(name)
        return getattr(self.world_cls, name)

    def cycle_keys(self):
        return _probe, KarelWorld.snapshot

    def abstraction(self) -> Callable[[KarelWorld], int]:
        # Same bits as Domain.abstraction, in one call.
        return self.world_cls.abstract_state

    def render_text(self, world: KarelWorld) -> str:
        from pbrlang.domains.karel.render import render_text

        return render_text(world)

    PICTURE_SIDE: ClassVar[int] = 2048
    """The default picture's longest side in pixels: 16-pixel cells up to 128 cells a
    side, smaller cells beyond, so one frame of a large grid stays a few MB."""

    def render_rgb(self, world: KarelWorld, cell: int | None = None) -> Any:
        from pbrlang.domains.karel.render import render_rgb

        if cell is None:
            cell = max(1, min(16, self.PICTURE_SIDE // max(world.height, world.width)))
        return render_rgb(world, cell=cell)

    def describe(self) -> str:
        extras = "".join(f", {k}={getattr(self, k)}" for k in self.extra_args)
        return (
            f"{(type(self).__doc__ or '').strip()}\n\n"
            f"Configuration: {self.height}x{self.width}, blocked_move={self.blocked_move}, "
            f"horizon={self.horizon}{extras}."
        )

    # -- helpers for generators ---------------------------------------------------
    def _new_world(
        self,
        walls: bytearray,
        markers: bytearray,
        agent: tuple[int, int],
        dir: int,
        hot: bytes | None = None,
        mhot: bytes | None = None,
    ) -> Any:
        world = self.world_cls(self.height, self.width, walls, markers, agent, dir, self.blocked_move)
        n = self.height * self.width
        if hot is not None:
            world._hot = hot if len(hot) == n else hot * n
        if mhot is not None:
            world._mhot = mhot if len(mhot) == n else mhot * n
        return world

    def _border(self) -> bytearray:
        h, w = self.height, self.width
        walls = bytearray(h * w)
        walls[: w] = b"\x01" * w
        walls[(h - 1) * w :] = b"\x01" * w
        for r in range(h):
            walls[r * w] = walls[r * w + w - 1] = 1
        return walls
