"""The Karel world: a fast, pure-Python grid simulator (paper eq. 7, LEAPS semantics).

State layout (everything flat, indexed ``r * width + c``):

* ``walls``   -- ``bytearray``, 1 where a wall is; the border is always wall.
* ``markers`` -- ``bytearray``, markers on each cell, 0..``MAX_MARKERS``.
* ``pos``     -- the agent's flat cell index; ``dir`` its heading, 0..3 = N, E, S, W
  (the LEAPS channel order).
* ``done``    -- the episode has ended; every skill is then a no-op returning 0.
* ``score``   -- the task score credited so far: the sum of all rewards returned.
* ``total``   -- markers in the whole grid, kept up to date by ``pickUp``/``put``.

Predicates (``frontIsClear``, ``leftIsClear``, ``rightIsClear``, ``present``) and
skills (``move``, ``turnLeft``, ``turnRight``, ``pickUp``, ``put``) are plain methods,
so ``KarelWorld.move`` is an unbound function ``f(world) -> reward`` that costs one
Python call.  ``present``/``pickUp``/``put`` take (and ignore) the object argument
``marker`` of the signature.

Tasks are subclasses (see :mod:`pbrlang.domains.karel.tasks`) that keep their score
incrementally through three hooks, each only called where the task asked for it:

* ``_on_enter(p)``  after the agent moves into a cell ``p`` with ``_hot[p]`` set;
* ``_on_pick(p)`` / ``_on_put(p)`` after a marker change on a cell with ``_mhot[p]``.

Each hook returns the reward of the step (the change of the task score) and may set
``done``.  Nothing ever scans the grid during a step.
"""

from __future__ import annotations

from typing import Any

N, E, S, W = 0, 1, 2, 3
DIRECTIONS = "NESW"
ARROWS = "^>v<"
MAX_MARKERS = 10
BLOCKED_MOVES = ("noop", "turn_around", "crash")
"""What ``move`` into a wall does: stay (the paper's artifact), turn 180° (LEAPS), or end."""

NUM_CHANNELS = 16
"""Observation channels: 0-3 agent facing N/E/S/W, 4 wall, 5-15 one-hot 0..10 markers."""


_TO_BIT = bytes([0] + [1] * 255)


def _direction(d: Any) -> int:
    if isinstance(d, str):
        if len(d) == 1:
            if d.upper() in DIRECTIONS:
                return DIRECTIONS.index(d.upper())
            if d in ARROWS:
                return ARROWS.index(d)
        raise ValueError(f"bad direction {d!r}: use one of N, E, S, W")
    if isinstance(d, int) and not isinstance(d, bool) and 0 <= d <= 3:
        return d
    raise ValueError(f"bad direction {d!r}: use 0..3 or one of N, E, S, W")


class KarelWorld:
    """One Karel episode's mutable state plus its predicates and skills."""

    __slots__ = (
        "height",
        "width",
        "walls",
        "markers",
        "pos",
        "dir",
        "done",
        "score",
        "total",
        "_off",
        "_loff",
        "_roff",
        "_bm",
        "_hot",
        "_mhot",
    )

    # Task-specific slots that belong in snapshot() (subclasses extend this).
    _SNAPSHOT_EXTRA: tuple[str, ...] = ()

    def __init__(
        self,
        height: int,
        width: int,
        walls: bytes | bytearray | None = None,
        markers: bytes | bytearray | None = None,
        agent: tuple[int, int] = (1, 1),
        dir: int | str = E,
        blocked_move: str = "noop",
    ) -> None:
        """A world of ``height`` x ``width`` cells (row-major ``walls``/``markers``).

        The border is forced to wall; ``agent`` is ``(row, col)``; ``dir`` is 0..3 or
        one of ``"NESW"``; ``blocked_move`` is one of :data:`BLOCKED_MOVES`.
        """
        if height < 3 or width < 3:
            raise ValueError(f"a Karel grid needs at least 3x3 cells, got {height}x{width}")
        n = height * width
        self.height = height
        self.width = width
        if walls is None:
            walls = bytearray(n)
        if markers is None:
            markers = bytearray(n)
        if len(walls) != n or len(markers) != n:
            raise ValueError(f"walls and markers need {n} cells")
        self.walls = bytearray(walls).translate(_TO_BIT)
        for c in range(width):  # the border is wall
            self.walls[c] = self.walls[n - width + c] = 1
        for r in range(height):
            self.walls[r * width] = self.walls[r * width + width - 1] = 1
        self.markers = bytearray(markers)
        if max(self.markers, default=0) > MAX_MARKERS:
            raise ValueError(f"at most {MAX_MARKERS} markers per cell")
        r, c = agent
        if not (0 <= r < height and 0 <= c < width) or self.walls[r * width + c]:
            raise ValueError(f"agent at {agent} is outside the grid or on a wall")
        self.pos = r * width + c
        self.dir = _direction(dir)
        self.done = False
        self.score = 0.0
        self.total = sum(self.markers)
        self._off = (-width, 1, width, -1)
        self._loff = (-1, -width, 1, width)
        self._roff = (1, width, -1, -width)
        if blocked_move not in BLOCKED_MOVES:
            raise ValueError(f"blocked_move must be one of {', '.join(BLOCKED_MOVES)}, got {blocked_move!r}")
        self._bm = BLOCKED_MOVES.index(blocked_move)
        self._hot = bytes(n)
        self._mhot = bytes(n)

    # ------------------------------------------------------------------ predicates
    def frontIsClear(self) -> bool:
        return not self.walls[self.pos + self._off[self.dir]]

    def leftIsClear(self) -> bool:
        return not self.walls[self.pos + self._loff[self.dir]]

    def rightIsClear(self) -> bool:
        return not self.walls[self.pos + self._roff[self.dir]]

    def present(self, _obj: Any = None) -> bool:
        return self.markers[self.pos] != 0

    def abstract_state(self) -> int:
        """alpha(sigma): bits frontIsClear, leftIsClear, rightIsClear, present(marker)."""
        walls, p, d = self.walls, self.pos, self.dir
        return (
            (0 if walls[p + self._off[d]] else 1)
            | (0 if walls[p + self._loff[d]] else 2)
            | (0 if walls[p + self._roff[d]] else 4)
            | (8 if self.markers[p] else 0)
        )

    # ---------------------------------------------------------------------- skills
    def move(self) -> float:
        if self.done:
            return 0.0
        p = self.pos + self._off[self.dir]
        if self.walls[p]:
            bm = self._bm
            if bm == 1:
                self.dir ^= 2  # N<->S, E<->W
            elif bm == 2:
                self.done = True
            return 0.0
        self.pos = p
        if self._hot[p]:
            return self._on_enter(p)
        return 0.0

    def turnLeft(self) -> float:
        if self.done:
            return 0.0
        self.dir = (self.dir - 1) & 3
        return 0.0

    def turnRight(self) -> float:
        if self.done:
            return 0.0
        self.dir = (self.dir + 1) & 3
        return 0.0

    def pickUp(self, _obj: Any = None) -> float:
        if self.done:
            return 0.0
        p = self.pos
        n = self.markers[p]
        if not n:
            return 0.0
        self.markers[p] = n - 1
        self.total -= 1
        if self._mhot[p]:
            return self._on_pick(p)
        return 0.0

    def put(self, _obj: Any = None) -> float:
        if self.done:
            return 0.0
        p = self.pos
        n = self.markers[p]
        if n >= MAX_MARKERS:
            return 0.0
        self.markers[p] = n + 1
        self.total += 1
        if self._mhot[p]:
            return self._on_put(p)
        return 0.0

    # ------------------------------------------------------------------ task hooks
    def _on_enter(self, p: int) -> float:
        return 0.0

    def _on_pick(self, p: int) -> float:
        return 0.0

    def _on_put(self, p: int) -> float:
        return 0.0

    def _credit(self, new_score: float) -> float:
        """Set the score and return its change (the reward of this step)."""
        r = new_score - self.score
        self.score = new_score
        return r

    def true_score(self) -> float:
        """The task score of the current state, recomputed from scratch (for checks)."""
        return 0.0

    # ---------------------------------------------------------------- conveniences
    SKILL_NAMES = ("move", "turnLeft", "turnRight", "pickUp", "put")
    PREDICATE_NAMES = ("frontIsClear", "leftIsClear", "rightIsClear", "present")

    def step(self, action: int) -> float:
        """Run skill number ``action`` (0..4 = move, turnLeft, turnRight, pickUp, put)."""
        return getattr(type(self), self.SKILL_NAMES[action])(self)

    @property
    def row(self) -> int:
        return self.pos // self.width

    @property
    def col(self) -> int:
        return self.pos % self.width

    @property
    def agent(self) -> tuple[int, int, str]:
        """``(row, col, direction letter)``."""
        return self.pos // self.width, self.pos % self.width, DIRECTIONS[self.dir]

    @property
    def blocked_move(self) -> str:
        return BLOCKED_MOVES[self._bm]

    def index(self, r: int, c: int) -> int:
        return r * self.width + c

    def is_wall(self, r: int, c: int) -> bool:
        return bool(self.walls[r * self.width + c])

    def markers_at(self, r: int, c: int) -> int:
        return self.markers[r * self.width + c]

    def place_agent(self, r: int, c: int, dir: int | str | None = None) -> None:
        """Teleport the agent (for tests and map editing; runs no task hook)."""
        p = r * self.width + c
        if not (0 <= r < self.height and 0 <= c < self.width) or self.walls[p]:
            raise ValueError(f"cannot place the agent at ({r}, {c})")
        self.pos = p
        if dir is not None:
            self.dir = _direction(dir)

    # ------------------------------------------------------------- copy & compare
    def copy(self) -> "KarelWorld":
        """An independent copy (grid buffers duplicated, per-episode constants shared)."""
        copier = type(self).__dict__.get("_copier")
        if copier is None:
            copier = type(self)._build_copier()
        return copier(self)

    # Task slots holding mutable containers that copy() must duplicate.
    _COPY_MUTABLE: tuple[str, ...] = ()

    @classmethod
    def _all_slots(cls) -> tuple[str, ...]:
        names: list[str] = []
        for klass in reversed(cls.__mro__):
            for name in klass.__dict__.get("__slots__", ()):
                if name not in names:
                    names.append(name)
        return tuple(names)

    @classmethod
    def _build_copier(cls):
        # Generated straight-line code: ~10x faster than a getattr/setattr loop.
        mutable = {"walls", "markers", *cls._COPY_MUTABLE}
        lines = ["def copier(self):", "    new = new_(cls)"]
        for name in cls._all_slots():
            tail = ".copy()" if name in mutable else ""
            lines.append(f"    new.{name} = self.{name}{tail}")
        lines.append("    return new")
        namespace: dict[str, Any] = {"new_": object.__new__, "cls": cls}
        exec("\n".join(lines), namespace)
        copier = namespace["copier"]
        setattr(cls, "_copier", staticmethod(copier))
        return copier

    def snapshot(self) -> tuple:
        """A hashable picture of the full state (grid, agent, done, task counters)."""
        return (
            type(self).__name__,
            self.height,
            self.width,
            bytes(self.walls),
            bytes(self.markers),
            self.pos,
            self.dir,
            self.done,
            self.score,
            *(_freeze(getattr(self, name)) for name in self._SNAPSHOT_EXTRA),
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, KarelWorld):
            return NotImplemented
        return self.snapshot() == other.snapshot()

    __hash__ = None  # type: ignore[assignment]  # mutable; hash snapshot() instead

    def __repr__(self) -> str:
        r, c, d = self.agent
        return (
            f"<{type(self).__name__} {self.height}x{self.width} agent=({r}, {c}, {d}) "
            f"markers={self.total} score={self.score:g}{' done' if self.done else ''}>"
        )

    # ---------------------------------------------------------------- observation
    def observation(self, dtype: Any = bool) -> Any:
        """The LEAPS ``H x W x 16`` state tensor as a numpy array (built on demand)."""
        import numpy as np  # deferred: stepping the world never needs numpy

        h, w = self.height, self.width
        flat = np.zeros((h * w, NUM_CHANNELS), dtype=dtype)
        counts = np.frombuffer(bytes(self.markers), dtype=np.uint8)
        flat[np.arange(h * w), 5 + counts] = 1
        flat[:, 4] = np.frombuffer(bytes(self.walls), dtype=np.uint8)
        flat[self.pos, self.dir] = 1
        return flat.reshape(h, w, NUM_CHANNELS)

    # ------------------------------------------------------------------ text maps
    @staticmethod
    def from_map(text: str, blocked_move: str = "noop") -> "KarelWorld":
        """A plain (task-less) world from a text map (see :mod:`pbrlang.domains.karel.maps`)."""
        from pbrlang.domains.karel.maps import load

        return load(text, blocked_move=blocked_move)

    def to_map(self) -> str:
        from pbrlang.domains.karel.maps import dump

        return dump(self)


def _freeze(x: Any) -> Any:
    if isinstance(x, (bytearray, list)):
        return tuple(x)
    if isinstance(x, (set, frozenset)):
        return tuple(sorted(x))
    return x
