"""Text maps of Karel worlds: load one from text and dump one to text.

Format (one character per cell, one line per row, row 0 first)::

    agent: 1 2 E        <- optional header lines ``key: value`` before the grid
    #####
    #.>2#
    #X..#
    #####

* ``#`` wall (the whole border must be wall), ``.`` (or ``0``) an empty cell,
  ``1``-``9`` that many markers, ``X`` ten markers (the maximum).
* ``^ > v <`` the agent facing N, E, S, W on an empty cell.
* To put the agent on a cell holding markers, write the cell's count in the grid
  and give the agent in a header line ``agent: ROW COL DIR`` (0-based row and
  column, ``DIR`` one of N E S W); :func:`dump` does this automatically.

Blank lines around the map are ignored, and the block may be indented as a whole
(it is dedented first).  Bad maps raise :class:`MapError` (a ``ValueError``) whose
message starts with ``line L, col C:`` (1-based, counted in the dedented text).
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass

from pbrlang.domains.karel.world import ARROWS, DIRECTIONS, MAX_MARKERS, KarelWorld

WALL = "#"
EMPTY = "."
TEN = "X"
_CELL_HELP = "use # . 0-9 X ^ > v <"


class MapError(ValueError):
    """A malformed text map; ``line``/``col`` are 1-based (0 when not tied to a cell)."""

    def __init__(self, message: str, line: int = 0, col: int = 0):
        self.line, self.col, self.reason = line, col, message
        where = f"line {line}, col {col}: " if line and col else (f"line {line}: " if line else "")
        super().__init__(where + message)


@dataclass
class KarelMap:
    """The parsed content of a text map."""

    height: int
    width: int
    walls: bytearray
    markers: bytearray
    agent: tuple[int, int]
    dir: int


def parse(text: str) -> KarelMap:
    """Parse a text map (see the module docstring) without building a world."""
    lines = textwrap.dedent(text).split("\n")
    lines = [ln.rstrip() for ln in lines]
    first = 0
    while first < len(lines) and not lines[first]:
        first += 1
    header_agent: tuple[int, int, int, int] | None = None  # r, c, dir, line number
    i = first
    while i < len(lines) and ":" in lines[i]:
        lineno = i + 1
        key, _, value = lines[i].partition(":")
        key = key.strip().lower()
        if key != "agent":
            raise MapError(f"unknown header {key!r} (the only header is 'agent: ROW COL DIR')", lineno, 1)
        parts = value.split()
        if len(parts) != 3 or not parts[0].lstrip("-").isdigit() or not parts[1].lstrip("-").isdigit():
            raise MapError("header must read 'agent: ROW COL DIR', e.g. 'agent: 3 1 E'", lineno, 1)
        d = parts[2].upper()
        if d not in DIRECTIONS or len(d) != 1:
            raise MapError(f"agent direction {parts[2]!r} must be one of N, E, S, W", lineno, 1)
        if header_agent is not None:
            raise MapError("the agent is given twice", lineno, 1)
        header_agent = (int(parts[0]), int(parts[1]), DIRECTIONS.index(d), lineno)
        i += 1
    grid_start = i
    rows: list[str] = []
    while i < len(lines) and lines[i]:
        rows.append(lines[i])
        i += 1
    for j in range(i, len(lines)):
        if lines[j]:
            raise MapError("text after the end of the grid (rows must be contiguous)", j + 1, 1)
    if not rows:
        raise MapError("the map has no grid rows", grid_start + 1 if grid_start < len(lines) else 0)
    width = len(rows[0])
    height = len(rows)
    for k, row in enumerate(rows):
        if len(row) != width:
            raise MapError(
                f"row has {len(row)} cells but the first row has {width}",
                grid_start + k + 1,
                min(len(row), width) + 1,
            )
    if height < 3 or width < 3:
        raise MapError(f"a map needs at least 3x3 cells, got {height}x{width}", grid_start + 1, 1)

    walls = bytearray(height * width)
    markers = bytearray(height * width)
    agent: tuple[int, int, int] | None = None
    for r, row in enumerate(rows):
        lineno = grid_start + r + 1
        for c, ch in enumerate(row):
            p = r * width + c
            if ch == WALL:
                walls[p] = 1
            elif ch in ".0":
                pass
            elif "1" <= ch <= "9":
                markers[p] = ord(ch) - ord("0")
            elif ch == TEN:
                markers[p] = MAX_MARKERS
            elif ch in ARROWS:
                if agent is not None or header_agent is not None:
                    raise MapError("a second agent (one agent per map)", lineno, c + 1)
                agent = (r, c, ARROWS.index(ch))
            else:
                raise MapError(f"unknown character {ch!r} ({_CELL_HELP})", lineno, c + 1)
            on_border = r in (0, height - 1) or c in (0, width - 1)
            if on_border and not walls[p]:
                raise MapError(f"border cell ({r}, {c}) must be a wall '#'", lineno, c + 1)
    if header_agent is not None:
        r, c, d, lineno = header_agent
        if not (0 <= r < height and 0 <= c < width):
            raise MapError(f"agent at ({r}, {c}) is outside the {height}x{width} grid", lineno, 1)
        if walls[r * width + c]:
            raise MapError(f"agent at ({r}, {c}) stands on a wall", lineno, 1)
        agent = (r, c, d)
    if agent is None:
        raise MapError("the map has no agent (put ^ > v < on a cell, or an 'agent:' header)")
    return KarelMap(height, width, walls, markers, (agent[0], agent[1]), agent[2])


def load(text: str, blocked_move: str = "noop", world_cls: type[KarelWorld] = KarelWorld) -> KarelWorld:
    """A world from a text map."""
    m = parse(text)
    return world_cls(m.height, m.width, m.walls, m.markers, m.agent, m.dir, blocked_move)


def _cell(world: KarelWorld, p: int) -> str:
    if world.walls[p]:
        return WALL
    n = world.markers[p]
    if n == 0:
        return EMPTY
    return TEN if n >= MAX_MARKERS else str(n)


def dump(world: KarelWorld, header: bool | None = None) -> str:
    """The text map of ``world`` (``load(dump(w))`` gives back the grid and agent).

    ``header=None`` writes an ``agent:`` header only when the agent stands on markers;
    ``True`` always writes it (and no arrow), ``False`` never (markers under the agent
    are then hidden by the arrow).
    """
    h, w = world.height, world.width
    if header is None:
        header = world.markers[world.pos] != 0
    out: list[str] = []
    if header:
        r, c, d = world.agent
        out.append(f"agent: {r} {c} {d}")
    for r in range(h):
        base = r * w
        chars = []
        for c in range(w):
            p = base + c
            if p == world.pos and not header:
                chars.append(ARROWS[world.dir])
            else:
                chars.append(_cell(world, p))
        out.append("".join(chars))
    return "\n".join(out) + "\n"
