"""The Karel tasks of LEAPS (Trivedi et al. 2021) and HPRL's DoorKey, as pbrlang domains.

Each task is two classes:

* a *world* subclass of :class:`~pbrlang.domains.karel.world.KarelWorld` that keeps
  the task score incrementally through the world's hooks (``_on_enter``,
  ``_on_pick``, ``_on_put``) -- the reward of a step is the change of the score, so
  an episode's total reward is its final score and 1.0 means solved;
* a :class:`~pbrlang.domains.base.Domain` subclass that parses the env args, draws
  initial states (``reset(seed)`` uses its own ``random.Random(seed)``) and exposes
  the world's predicates and skills as plain functions.

Sources (read, not copied): LEAPS ``karel_env/generator.py`` (initial states) and
``karel_env/karel.py`` (``_get_*_task_reward``: scores and ``done``); HPRL
``karel_env/karel_option_key2door.py`` and ``generator_option_key2door.py`` for
DoorKey.  Deviations are listed in each task's docstring and in docs/domains/karel.md.
"""

from __future__ import annotations

import random
from typing import Any, Callable, ClassVar

from pbrlang.domains.base import BadEnvArg, Domain, PredicateSig, Signature, SkillSig
from pbrlang.domains.karel.world import BLOCKED_MOVES, DIRECTIONS, E, S, KarelWorld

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

_ALL = b"\x01"
_NONE = b"\x00"


# =============================================================================
# Task worlds: incremental scores
# =============================================================================


class StairClimberWorld(KarelWorld):
    """Score 1 on the marker's cell, -1 on a cell off the stairs, 0 on the stairs."""

    __slots__ = ("goal", "_pscore")
    _SNAPSHOT_EXTRA = ("goal",)

    def _on_enter(self, p: int) -> float:  # _hot: every free cell
        if p == self.goal:
            self.done = True
            s = 1.0
        else:
            s = self._pscore[p]  # shared: 0.0 on the stairs, -1.0 off them
        r = s - self.score
        self.score = s
        return r

    def true_score(self) -> float:
        return 1.0 if self.pos == self.goal else self._pscore[self.pos]


class FourCornersWorld(KarelWorld):
    """Score 0.25 per corner holding exactly one marker; 0 if any marker lies elsewhere."""

    __slots__ = ("_corners",)

    def _rescore(self, p: int) -> float:  # _mhot: every cell
        m = self.markers
        c0, c1, c2, c3 = self._corners
        ok = (m[c0] == 1) + (m[c1] == 1) + (m[c2] == 1) + (m[c3] == 1)
        s = 0.25 * ok if self.total == ok else 0.0
        if ok == 4 and self.total == 4:
            self.done = True
        r = s - self.score
        self.score = s
        return r

    _on_pick = _on_put = _rescore

    def true_score(self) -> float:
        m = self.markers
        ok = sum(m[c] == 1 for c in self._corners)
        return 0.25 * ok if sum(m) == ok else 0.0


class TopOffWorld(KarelWorld):
    """LEAPS TopOff: count correct bottom-row cells from column 1 up to the agent's column.

    A bottom-row cell is correct when it holds 2 markers where it started with 1, and
    0 where it started empty; counting stops at the first incorrect cell.  Ending on
    the bottom-right cell with every cell correct adds 1; the count is divided by
    ``width - 1``.  The score can be nonzero in the initial state (column 1 empty and
    correct), so every skill re-syncs the O(1) score: the first step credits it.
    """

    __slots__ = ("_target", "_fb", "_row", "_end")
    _SNAPSHOT_EXTRA = ("_target", "_fb")

    def _sync(self) -> float:
        w = self.width
        c = self.pos % w
        fb = self._fb
        k = c if c < fb else fb - 1
        if k == w - 2 and self.pos == self._end:
            k += 1
            self.done = True
        s = k / (w - 1)
        r = s - self.score
        self.score = s
        return r

    def _on_change(self, p: int) -> float:  # _mhot: bottom-row interior cells
        c = p - self._row
        t = self._target
        m = self.markers
        fb = self._fb
        if m[p] != t[c]:
            if c < fb:
                self._fb = c
        elif c == fb:
            w = self.width
            row = self._row
            c += 1
            while c < w - 1 and m[row + c] == t[c]:
                c += 1
            self._fb = c
        return 0.0

    _on_pick = _on_put = _on_change

    def move(self) -> float:
        return KarelWorld.move(self) + self._sync()

    def turnLeft(self) -> float:
        return KarelWorld.turnLeft(self) + self._sync()

    def turnRight(self) -> float:
        return KarelWorld.turnRight(self) + self._sync()

    def pickUp(self, _obj: Any = None) -> float:
        return KarelWorld.pickUp(self) + self._sync()

    def put(self, _obj: Any = None) -> float:
        return KarelWorld.put(self) + self._sync()

    def true_score(self) -> float:
        w, h = self.width, self.height
        row = (h - 2) * w
        k = 0
        for c in range(1, self.pos % w + 1):
            if self.markers[row + c] != self._target[c]:
                break
            k += 1
        if k == w - 2 and self.pos == self._end:
            k += 1
        return k / (w - 1)


class MazeWorld(KarelWorld):
    """Score 1 on reaching the marker's cell (episode ends); -1 while the world holds
    more markers than at the start (the paper's penalty for an extra marker)."""

    __slots__ = ("goal", "_base_total")
    _SNAPSHOT_EXTRA = ("goal",)

    def _on_enter(self, p: int) -> float:  # _hot: the goal cell only
        self.done = True
        s = -1.0 if self.total > self._base_total else 1.0
        r = s - self.score
        self.score = s
        return r

    def _rescore(self, p: int) -> float:  # _mhot: every cell
        s = -1.0 if self.total > self._base_total else (1.0 if self.pos == self.goal else 0.0)
        r = s - self.score
        self.score = s
        return r

    _on_pick = _on_put = _rescore

    def true_score(self) -> float:
        if sum(self.markers) > self._base_total:
            return -1.0
        return 1.0 if self.pos == self.goal else 0.0


class CleanHouseWorld(KarelWorld):
    """Score: the fraction of the marker cells ("trash") that hold no marker."""

    __slots__ = ("targets", "_clean")
    _SNAPSHOT_EXTRA = ("targets",)

    def _on_pick(self, p: int) -> float:  # _mhot: the target cells
        if not self.markers[p]:
            self._clean += 1
        return self._rescore()

    def _on_put(self, p: int) -> float:
        if self.markers[p] == 1:
            self._clean -= 1
        return self._rescore()

    def _rescore(self) -> float:
        n = len(self.targets)
        s = self._clean / n
        if self._clean == n:
            self.done = True
        r = s - self.score
        self.score = s
        return r

    def true_score(self) -> float:
        return sum(self.markers[t] == 0 for t in self.targets) / len(self.targets)


class HarvesterWorld(KarelWorld):
    """Score: (initial markers - markers left) / initial markers."""

    __slots__ = ("_n0",)
    _SNAPSHOT_EXTRA = ("_n0",)

    def _rescore(self, p: int) -> float:  # _mhot: every cell
        s = (self._n0 - self.total) / self._n0
        if self.total == 0:
            self.done = True
        r = s - self.score
        self.score = s
        return r

    _on_pick = _on_put = _rescore

    def true_score(self) -> float:
        return (self._n0 - sum(self.markers)) / self._n0


class DoorKeyWorld(KarelWorld):
    """HPRL DoorKey: 0.5 for picking the key (which opens the door for good), another
    0.5 while the target cell holds 2 markers (with the key still picked); minus
    0.0001 per marker beyond 2 in the world."""

    __slots__ = ("key", "target", "doors", "door_open")
    _SNAPSHOT_EXTRA = ("key", "target", "door_open")

    def _rescore(self, p: int) -> float:  # _mhot: every cell
        m = self.markers
        s = 0.0
        if not m[self.key]:
            if not self.door_open:
                for d in self.doors:
                    self.walls[d] = 0
                self.door_open = True
            s = 1.0 if m[self.target] == 2 else 0.5
        extra = self.total - 2
        if extra > 0:
            s -= 0.0001 * extra
        if s == 1.0:
            self.done = True
        r = s - self.score
        self.score = s
        return r

    _on_pick = _on_put = _rescore

    def true_score(self) -> float:
        m = self.markers
        s = 0.0
        if not m[self.key]:
            s = 1.0 if m[self.target] == 2 else 0.5
        extra = sum(m) - 2
        return s - 0.0001 * extra if extra > 0 else s


# =============================================================================
# Env args
# =============================================================================


MAX_SIDE = 1000
"""The largest grid side: a 1000x1000 world is 1 MB a buffer and resets in seconds
(Maze); far larger grids would exhaust memory before the first step."""


def _int_arg(name: str, lo: int = 1, hi: int | None = None) -> Callable[[Any], int]:
    def parse(v: Any) -> int:
        if isinstance(v, bool):
            raise BadEnvArg(f"env arg {name} must be an integer, got {v!r}")
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        if isinstance(v, str):
            try:
                v = int(v.strip())
            except ValueError:
                raise BadEnvArg(f"env arg {name} must be an integer, got {v!r}") from None
        if not isinstance(v, int):
            raise BadEnvArg(f"env arg {name} must be an integer, got {v!r}")
        if v < lo:
            raise BadEnvArg(f"env arg {name} must be >= {lo}, got {v}")
        if hi is not None and v > hi:
            raise BadEnvArg(f"env arg {name} must be <= {hi} (allowed: {lo}..{hi}), got {v}")
        return v

    return parse


def _prob_arg(name: str) -> Callable[[Any], float]:
    def parse(v: Any) -> float:
        if isinstance(v, bool):
            raise BadEnvArg(f"env arg {name} must be a number in [0, 1], got {v!r}")
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise BadEnvArg(f"env arg {name} must be a number in [0, 1], got {v!r}") from None
        if not 0.0 <= x <= 1.0:
            raise BadEnvArg(f"env arg {name} must be in [0, 1], got {x}")
        return x

    return parse


def _choice_arg(name: str, choices: tuple[str, ...]) -> Callable[[Any], str]:
    def parse(v: Any) -> str:
        if not isinstance(v, str) or v.strip().lower() not in choices:
            raise BadEnvArg(f"env arg {name} must be one of {', '.join(choices)}, got {v!r}")
        return v.strip().lower()

    return parse


def _blocked_arg(v: Any) -> str:
    if not isinstance(v, str) or v.strip().lower() not in BLOCKED_MOVES:
        raise BadEnvArg(f"env arg blocked_move must be one of {', '.join(BLOCKED_MOVES)}, got {v!r}")
    return v.strip().lower()


# =============================================================================
# Domains
# =============================================================================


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
        h, w = self._parse_size(env_args)
        self.height, self.width = h, w
        self.blocked_move = _blocked_arg(env_args.get("blocked_move", "noop"))
        for name, (default, parse) in self.extra_args.items():
            setattr(self, name, parse(env_args[name]) if name in env_args else default)
        if "horizon" in env_args:
            self.horizon = _int_arg("horizon")(env_args["horizon"])
        else:
            self.horizon = self.default_horizon(h, w)
        self._cache: dict[Any, KarelWorld] = {}
        self._cache_limit = max(16, min(4096, self.CACHE_CELLS // (h * w)))

    def _parse_size(self, env_args: dict[str, Any]) -> tuple[int, int]:
        lo, hi = self.min_size, MAX_SIDE
        size = _int_arg("size", lo, hi)(env_args["size"]) if env_args.get("size") is not None else None
        h = _int_arg("height", lo, hi)(env_args["height"]) if env_args.get("height") is not None else None
        w = _int_arg("width", lo, hi)(env_args["width"]) if env_args.get("width") is not None else None
        if size is not None:
            if (h is not None and h != size) or (w is not None and w != size):
                raise BadEnvArg(f"env arg size={size} contradicts height={h} / width={w}")
            h = w = size
        h = self.default_height if h is None else h
        w = self.default_width if w is None else w
        if self.fixed_layout and (h, w) != (self.default_height, self.default_width):
            raise BadEnvArg(
                f"{self.id or type(self).__name__} uses a fixed "
                f"{self.default_height}x{self.default_width} map and cannot be resized "
                f"(got {h}x{w}); leave size/height/width unset"
            )
        return h, w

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


class StairClimber(KarelTask):
    """StairClimber (LEAPS).

    Description: a diagonal staircase of walls (two cells thick) rises from the
    bottom-left to the top-right of a 12x12 box.  The agent starts on a stair cell
    facing East; a single marker lies on a higher stair cell.  Climb to the marker.

    Actions: move, turnLeft, turnRight, pickUp(marker), put(marker).

    Predicates: frontIsClear, leftIsClear, rightIsClear, present(marker).

    Reward: the score is 1 on the marker's cell, -1 on any cell off the stairs (LEAPS
    ``agent_valid_positions``: the two cells above each stair), 0 otherwise; each step
    is rewarded with the change of the score.  As in LEAPS the -1 lasts only while the
    agent is off the stairs (stepping back on gives it back).

    Termination: reaching the marker (LEAPS ``done``); the skill-call horizon
    (default 10 x side = 120 for 12x12; LEAPS caps demonstrations at 100 actions).

    Source: LEAPS ``generate_single_state_stair_climber`` and
    ``_get_stairClimber_task_reward``.  Agent and marker cells are two distinct
    random entries of the stair cells sorted by column, the agent on the lower one.
    """

    world_cls = StairClimberWorld
    gym_name = "StairClimber"
    id = "karel-stairclimber"
    min_size = 5

    def __init__(self, **env_args: Any) -> None:
        super().__init__(**env_args)
        self._layout()  # validates the size too

    def _layout(self) -> None:
        h, w = self.height, self.width
        walls = self._border()
        valid: set[tuple[int, int]] = set()
        init: set[tuple[int, int]] = set()

        def interior(r: int, c: int) -> bool:
            return 0 < r < h - 1 and 0 < c < w - 1

        c, r = 2, h - 1
        while r > 0 and c < w:
            walls[r * w + c] = walls[(r - 1) * w + c] = 1
            for cell, is_init in (((r - 1, c - 1), True), ((r - 2, c - 1), False), ((r - 2, c), True)):
                if interior(*cell):
                    valid.add(cell)
                    if is_init:
                        init.add(cell)
            c += 1
            r -= 1
        # Later stair walls never cover earlier stair cells on a square grid; on other
        # shapes drop any that did.
        valid = {x for x in valid if not walls[x[0] * w + x[1]]}
        self._init_cells = sorted((x for x in init if x in valid), key=lambda x: x[1])
        if len(self._init_cells) < 2:
            raise BadEnvArg(f"{self.id}: a {h}x{w} grid leaves fewer than 2 stair cells")
        self._walls = bytes(walls)
        pscore = [-1.0] * (h * w)
        for r0, c0 in valid:
            pscore[r0 * w + c0] = 0.0
        self._pscore = tuple(pscore)
        self._hot = bytes(0 if x else 1 for x in walls)

    def _generate(self, rng: random.Random) -> StairClimberWorld:
        n = len(self._init_cells)
        a = b = 0
        while a == b:
            a, b = rng.randrange(n), rng.randrange(n)
        agent, goal = self._init_cells[min(a, b)], self._init_cells[max(a, b)]
        w = self.width
        markers = bytearray(self.height * w)
        g = goal[0] * w + goal[1]
        markers[g] = 1
        world = self._new_world(bytearray(self._walls), markers, agent, E, hot=self._hot)
        world.goal = g
        world._pscore = self._pscore
        return world


class FourCorners(KarelTask):
    """FourCorners (LEAPS).

    Description: an empty 12x12 box; the agent starts in the bottom row at column 2
    facing East.  Put one marker in each of the four corners and nowhere else.

    Actions: move, turnLeft, turnRight, pickUp(marker), put(marker).

    Predicates: frontIsClear, leftIsClear, rightIsClear, present(marker).

    Reward: the score is 0.25 per corner holding exactly one marker, and 0 whenever
    the world holds any other marker; each step is rewarded with the change.

    Termination: all four corners done with no stray marker (score 1, LEAPS
    ``done``); the horizon (default 10 x side = 120 for 12x12; LEAPS: 100).

    Source: LEAPS ``generate_single_state_four_corners`` and
    ``_get_fourCorners_task_reward``.  Deterministic: every seed gives the same state.
    """

    world_cls = FourCornersWorld
    gym_name = "FourCorners"
    id = "karel-fourcorners"

    def _generate(self, rng: random.Random) -> FourCornersWorld:
        h, w = self.height, self.width
        world = self._new_world(self._border(), bytearray(h * w), (h - 2, 2), E, mhot=_ALL)
        world._corners = (w + 1, w + w - 2, (h - 2) * w + 1, (h - 2) * w + w - 2)
        return world


class TopOff(KarelTask):
    """TopOff (LEAPS).

    Description: a 12x12 box; some bottom-row cells (columns 1..w-3, each with
    probability ``marker_prob`` = 0.25) hold one marker, the bottom-right cell never.
    The agent starts at the bottom-left facing East.  Put a second marker on every
    marker, change nothing else, and end on the bottom-right cell.

    Actions: move, turnLeft, turnRight, pickUp(marker), put(marker).

    Predicates: frontIsClear, leftIsClear, rightIsClear, present(marker).

    Reward: the score counts the bottom-row cells from column 1 up to the agent's
    column that are correct (2 markers where one was, 0 where none was), stopping at
    the first incorrect one; standing on the bottom-right cell with all correct adds
    1; the count is divided by (width - 1).  Markers off the bottom row are ignored
    (as in LEAPS).  Each step is rewarded with the change of the score; the first
    step also credits the initial score (1/11 when column 1 starts empty), so the
    episode total is the final score.

    Termination: score 1 (LEAPS ``done``); the horizon (default 10 x side = 120).

    Source: LEAPS ``generate_single_state_chain_smoker(is_top_off=True)`` and
    ``_get_topOff_task_reward``.
    """

    world_cls = TopOffWorld
    gym_name = "TopOff"
    id = "karel-topoff"
    extra_args = {"marker_prob": (0.25, _prob_arg("marker_prob"))}
    marker_prob: float

    def _generate(self, rng: random.Random) -> TopOffWorld:
        h, w = self.height, self.width
        p = self.marker_prob
        row = (h - 2) * w
        markers = bytearray(h * w)
        target = bytearray(w)
        for c in range(1, w - 1):
            if rng.random() > 1 - p and c != w - 2:
                markers[row + c] = 1
                target[c] = 2
        mhot = bytearray(h * w)
        mhot[row + 1 : row + w - 1] = b"\x01" * (w - 2)
        world = self._new_world(self._border(), markers, (h - 2, 1), E, mhot=bytes(mhot))
        world._target = bytes(target)
        world._row = row
        world._end = row + w - 2
        fb = 1
        while fb < w - 1 and markers[row + fb] == target[fb]:
            fb += 1
        world._fb = fb
        return world


class Maze(KarelTask):
    """Maze (LEAPS randomMaze).

    Description: an 8x8 grid carved into a random perfect maze (LEAPS's randomized
    iterative DFS over the cells two apart, from the bottom-left cell); one marker
    on a random free cell.  The agent starts at the bottom-left facing East.  Find
    the marker.  LEAPS's DFS carves into every unvisited neighbour of a popped cell,
    so 8x8 has only 6 layouts; env arg ``maze_algorithm="backtracker"`` carves one
    neighbour at a time (the textbook recursive backtracker, more varied mazes).

    Actions: move, turnLeft, turnRight, pickUp(marker), put(marker).

    Predicates: frontIsClear, leftIsClear, rightIsClear, present(marker).

    Reward: the score is 1 on the marker's cell and -1 while the world holds more
    markers than at the start (the paper: "-1 if the agent attempts to place an
    extra marker"), 0 otherwise; each step is rewarded with the change.

    Termination: reaching the marker's cell (LEAPS ``done``; the score is then 1, or
    -1 after an extra marker); the horizon (default 4 x h x w = 256 for 8x8; LEAPS
    caps demonstrations at 100 actions).

    Source: LEAPS ``generate_single_state_random_maze`` and
    ``_get_randomMaze_task_reward``.  Deviation: the marker is never placed under
    the agent's start (LEAPS allows it, giving a solved zero-step episode).
    """

    world_cls = MazeWorld
    gym_name = "Maze"
    id = "karel-maze"
    default_height = 8
    default_width = 8
    extra_args = {"maze_algorithm": ("leaps", _choice_arg("maze_algorithm", ("leaps", "backtracker")))}
    maze_algorithm: str

    @classmethod
    def default_horizon(cls, height: int, width: int) -> int:
        return 4 * height * width

    def _generate(self, rng: random.Random) -> MazeWorld:
        h, w = self.height, self.width
        walls = bytearray(b"\x01" * (h * w))
        start = (h - 2, 1)
        visited = bytearray(h * w)

        def neighbors(r: int, c: int) -> list[tuple[int, int]]:
            out = []
            if r - 2 > 0:
                out.append((r - 2, c))
            if r + 2 < h - 1:
                out.append((r + 2, c))
            if c - 2 > 0:
                out.append((r, c - 2))
            if c + 2 < w - 1:
                out.append((r, c + 2))
            return out

        walls[start[0] * w + start[1]] = 0
        visited[start[0] * w + start[1]] = 1
        stack = [start]
        # LEAPS's iterative DFS has no ``break``: a popped cell carves into *every*
        # unvisited neighbour at once (on 8x8 only 6 layouts arise).  "backtracker"
        # is the textbook version that carves into one random neighbour at a time.
        one = self.maze_algorithm == "backtracker"
        while stack:
            cur = stack.pop()
            nbs = neighbors(*cur)
            rng.shuffle(nbs)
            for nb in nbs:
                q = nb[0] * w + nb[1]
                if not visited[q]:
                    stack.append(cur)
                    walls[((cur[0] + nb[0]) // 2) * w + (cur[1] + nb[1]) // 2] = 0
                    walls[q] = 0
                    visited[q] = 1
                    stack.append(nb)
                    if one:
                        break
        s = start[0] * w + start[1]
        free = [p for p in range(h * w) if not walls[p] and p != s]
        if not free:
            raise BadEnvArg(f"{self.id}: a {h}x{w} grid has no room for the marker")
        goal = free[rng.randrange(len(free))]
        markers = bytearray(h * w)
        markers[goal] = 1
        hot = bytearray(h * w)
        hot[goal] = 1
        world = self._new_world(walls, markers, start, E, hot=bytes(hot), mhot=_ALL)
        world.goal = goal
        world._base_total = 1
        return world


_CLEAN_HOUSE_MAP = (
    "######################",
    "#..##########.#......#",
    "#..#..........#####.##",
    "##.#................##",
    "##........#.........##",
    "###.#.###.#..###.#.###",
    "#...#...#....#...#..##",
    "#...#...#....#...#...#",
    "#...#...#....#...##..#",
    "#...#...##..##...##.##",
    "#...#...##..##...#..##",
    "#...#...##..##...#..##",
    "#...#...##..##...#..##",
    "######################",
)
"""LEAPS ``generate_single_state_clean_house`` world map ('-' -> '#', 0 -> '.')."""
_CLEAN_HOUSE_START = (1, 13)
_CLEAN_HOUSE_DUMPSTER = (2, 12)  # 2 markers next to the entrance ("end condition")
_CLEAN_HOUSE_EXCLUDED = {(1, 13), (2, 12), (3, 10), (4, 11), (5, 11), (6, 10)}


class CleanHouse(KarelTask):
    """CleanHouse (LEAPS).

    Description: LEAPS's fixed 14x22 house of rooms and corridors.  Ten markers
    ("trash") lie on random wall-adjacent cells in columns 1-12; two more markers
    lie at (2, 12) next to the entrance.  The agent starts at the entrance (1, 13)
    facing South.  Pick up all ten.

    Actions: move, turnLeft, turnRight, pickUp(marker), put(marker).

    Predicates: frontIsClear, leftIsClear, rightIsClear, present(marker).

    Reward: the score is the fraction of the ten trash cells holding no marker;
    each step is rewarded with the change.

    Termination: all ten picked (LEAPS ``done``); the horizon (default 1000, as in
    the paper's artifact; LEAPS caps demonstrations at 100 actions, too few for a
    full clean).  The map is fixed: size/height/width are rejected.

    Source: LEAPS ``generate_single_state_clean_house`` and
    ``_get_cleanHouse_task_reward``: candidate cells are free cells next to a wall
    in columns 0..12 (a right-hand neighbour only up to column 11), minus LEAPS's
    six hard-coded exclusions; ten are drawn uniformly without replacement.
    """

    world_cls = CleanHouseWorld
    gym_name = "CleanHouse"
    id = "karel-cleanhouse"
    default_height = 14
    default_width = 22
    fixed_layout = True

    @classmethod
    def default_horizon(cls, height: int, width: int) -> int:
        return 1000

    def __init__(self, **env_args: Any) -> None:
        super().__init__(**env_args)
        h, w = self.height, self.width
        walls = bytearray(1 if ch == "#" else 0 for row in _CLEAN_HOUSE_MAP for ch in row)
        self._walls = bytes(walls)

        def wall(r: int, c: int) -> bool:
            return bool(walls[r * w + c])

        cands: set[tuple[int, int]] = set()
        for r in range(h):
            for c in range(13):
                if not wall(r, c):
                    continue
                if r - 1 > 0 and not wall(r - 1, c):
                    cands.add((r - 1, c))
                if r + 1 < h - 1 and not wall(r + 1, c):
                    cands.add((r + 1, c))
                if c - 1 > 0 and not wall(r, c - 1):
                    cands.add((r, c - 1))
                if c + 1 < 12 and not wall(r, c + 1):
                    cands.add((r, c + 1))
        self._candidates = sorted(cands - _CLEAN_HOUSE_EXCLUDED)

    def _generate(self, rng: random.Random) -> CleanHouseWorld:
        h, w = self.height, self.width
        chosen = rng.sample(self._candidates, 10)
        markers = bytearray(h * w)
        markers[_CLEAN_HOUSE_DUMPSTER[0] * w + _CLEAN_HOUSE_DUMPSTER[1]] = 2
        targets = tuple(sorted(r * w + c for r, c in chosen))
        mhot = bytearray(h * w)
        for t in targets:
            markers[t] = 1
            mhot[t] = 1
        world = self._new_world(bytearray(self._walls), markers, _CLEAN_HOUSE_START, S, mhot=bytes(mhot))
        world.targets = targets
        world._clean = 0
        return world


class Harvester(KarelTask):
    """Harvester (LEAPS).

    Description: an 8x8 box with a marker on every interior cell (36); the agent
    starts at the bottom-left facing East.  Pick up every marker.

    Actions: move, turnLeft, turnRight, pickUp(marker), put(marker).

    Predicates: frontIsClear, leftIsClear, rightIsClear, present(marker).

    Reward: the score is (initial markers - markers left) / initial markers; each
    step is rewarded with the change (1/36 per marker on 8x8).

    Termination: no marker left (LEAPS ``done``); the horizon (default 4 x h x w =
    256 for 8x8; LEAPS caps demonstrations at 100 actions, the paper's artifact
    allows 1000 on its 12x12 variant).

    Source: LEAPS ``generate_single_state_harvester`` and
    ``_get_harvester_task_reward``.  ``marker_prob`` < 1 (LEAPS
    ``train_marker_prob``) puts markers on int(marker_prob x cells) random cells
    (at least one); the score then divides by that count, not by the cell count.
    """

    world_cls = HarvesterWorld
    gym_name = "Harvester"
    id = "karel-harvester"
    default_height = 8
    default_width = 8
    min_size = 3
    extra_args = {"marker_prob": (1.0, _prob_arg("marker_prob"))}
    marker_prob: float

    @classmethod
    def default_horizon(cls, height: int, width: int) -> int:
        return 4 * height * width

    def _generate(self, rng: random.Random) -> HarvesterWorld:
        h, w = self.height, self.width
        cells = [r * w + c for r in range(1, h - 1) for c in range(1, w - 1)]
        markers = bytearray(h * w)
        if self.marker_prob >= 1.0:
            chosen = cells
        else:
            chosen = rng.sample(cells, max(1, int(self.marker_prob * len(cells))))
        for p in chosen:
            markers[p] = 1
        world = self._new_world(self._border(), markers, (h - 2, 1), E, mhot=_ALL)
        world._n0 = len(chosen)
        return world


_DOORKEY_DOORS = ((2, 4), (3, 4))


class DoorKey(KarelTask):
    """DoorKey (HPRL's Karel-Hard; the paper's Fig. 2).

    Description: an 8x8 box split by a wall in column 4 into a left room (columns
    1-3) and a right room (columns 5-6).  The agent starts at a random cell of the
    left room facing East; the key (one marker) lies on a random left-room cell
    (possibly under the agent); the target (one marker) on a random right-room cell.
    Picking up the key opens the door cells (2, 4) and (3, 4) for good.  Put the key
    on the target.

    Actions: move, turnLeft, turnRight, pickUp(marker), put(marker).

    Predicates: frontIsClear, leftIsClear, rightIsClear, present(marker).

    Reward: the score is 0.5 once the key cell is empty, 1 when in addition the
    target cell holds 2 markers, minus 0.0001 per marker beyond 2 in the world;
    each step is rewarded with the change.

    Termination: score 1 (HPRL ``done``); the horizon (default 250, the paper
    artifact's limit).  The map is fixed: size/height/width are rejected.

    Source: HPRL ``generate_single_state_doorkey`` and ``_get_doorkey_task_reward``.
    Deviation: HPRL counts marker-holding *cells* for the penalty (its DoorKey caps
    cells at 2 markers); here it counts markers.
    """

    world_cls = DoorKeyWorld
    gym_name = "DoorKey"
    id = "karel-doorkey"
    default_height = 8
    default_width = 8
    fixed_layout = True

    @classmethod
    def default_horizon(cls, height: int, width: int) -> int:
        return 250

    def _generate(self, rng: random.Random) -> DoorKeyWorld:
        h, w = self.height, self.width
        walls = self._border()
        for r in range(h):
            walls[r * w + 4] = 1
        agent = (rng.randint(1, h - 2), rng.randint(1, 3))
        key = (rng.randint(1, h - 2), rng.randint(1, 3))
        target = (rng.randint(1, h - 2), rng.randint(5, w - 2))
        markers = bytearray(h * w)
        markers[key[0] * w + key[1]] = 1
        markers[target[0] * w + target[1]] = 1
        world = self._new_world(walls, markers, agent, E, mhot=_ALL)
        world.key = key[0] * w + key[1]
        world.target = target[0] * w + target[1]
        world.doors = tuple(r * w + c for r, c in _DOORKEY_DOORS)
        world.door_open = False
        return world


TASKS: dict[str, type[KarelTask]] = {
    cls.id: cls for cls in (StairClimber, FourCorners, TopOff, Maze, CleanHouse, Harvester, DoorKey)
}
"""Registered id -> task class."""

__all__ = [
    "KAREL_SIGNATURE",
    "TASKS",
    "KarelTask",
    "StairClimber",
    "FourCorners",
    "TopOff",
    "Maze",
    "CleanHouse",
    "Harvester",
    "DoorKey",
    "StairClimberWorld",
    "FourCornersWorld",
    "TopOffWorld",
    "MazeWorld",
    "CleanHouseWorld",
    "HarvesterWorld",
    "DoorKeyWorld",
    "DIRECTIONS",
]
