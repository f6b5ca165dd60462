"""Pictures of a Karel world: a text map and an RGB array.

* :func:`render_text` -- the text map of :mod:`pbrlang.domains.karel.maps`
  (``#`` wall, ``.`` empty, ``1``-``9``/``X`` markers, ``^ > v <`` the agent, an
  ``agent:`` header when it stands on markers); it loads back with ``maps.load``.
* :func:`render_rgb` -- an ``(H*cell, W*cell, 3)`` ``uint8`` image: walls dark,
  markers as blue dots (the count written in the dot when above 1), the agent as a
  red triangle pointing where it faces (with a small count badge when it stands on
  markers).  Cell tiles are cached per size, so a frame is a single numpy gather.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from pbrlang.domains.karel.maps import dump
from pbrlang.domains.karel.world import MAX_MARKERS, KarelWorld

BACKGROUND = (246, 244, 236)
GRID = (214, 210, 200)
WALL = (58, 60, 72)
MARKER = (40, 110, 220)
DIGIT = (255, 255, 255)
AGENT = (214, 48, 48)

_FONT = {  # 3x5 bitmaps, rows top to bottom
    "0": ("111", "101", "101", "101", "111"),
    "1": ("010", "110", "010", "010", "111"),
    "2": ("111", "001", "111", "100", "111"),
    "3": ("111", "001", "111", "001", "111"),
    "4": ("101", "101", "111", "001", "001"),
    "5": ("111", "100", "111", "001", "111"),
    "6": ("111", "100", "111", "101", "111"),
    "7": ("111", "001", "010", "010", "010"),
    "8": ("111", "101", "111", "101", "111"),
    "9": ("111", "101", "111", "001", "111"),
}


def render_text(world: KarelWorld) -> str:
    """The world's text map (loadable with :func:`pbrlang.domains.karel.maps.load`)."""
    return dump(world)


def _text_mask(text: str, scale: int) -> np.ndarray:
    cols = []
    for i, ch in enumerate(text):
        if i:
            cols.append(np.zeros((5, 1), dtype=bool))
        cols.append(np.array([[b == "1" for b in row] for row in _FONT[ch]], dtype=bool))
    mask = np.concatenate(cols, axis=1)
    return np.kron(mask, np.ones((scale, scale), dtype=bool))


def _stamp(tile: np.ndarray, mask: np.ndarray, color: tuple[int, int, int], cy: float, cx: float) -> None:
    """Paint ``mask`` onto ``tile`` centred at (cy, cx), clipped to the tile."""
    mh, mw = mask.shape
    y0 = int(round(cy - mh / 2))
    x0 = int(round(cx - mw / 2))
    cell = tile.shape[0]
    ys, xs = max(0, y0), max(0, x0)
    ye, xe = min(cell, y0 + mh), min(cell, x0 + mw)
    if ys >= ye or xs >= xe:
        return
    sub = mask[ys - y0 : ye - y0, xs - x0 : xe - x0]
    tile[ys:ye, xs:xe][sub] = color


def _grid(cell: int) -> tuple[np.ndarray, np.ndarray]:
    c = (np.arange(cell) + 0.5) / cell
    return c[:, None], c[None, :]  # v (rows), u (cols) in [0, 1]


@lru_cache(maxsize=16)
def _tiles(cell: int) -> np.ndarray:
    """Tile 0 empty, 1 wall, 1 + n for n markers (n = 1..10)."""
    tiles = np.empty((2 + MAX_MARKERS, cell, cell, 3), dtype=np.uint8)
    base = np.empty((cell, cell, 3), dtype=np.uint8)
    base[:] = BACKGROUND
    if cell >= 4:
        base[-1, :] = GRID
        base[:, -1] = GRID
    tiles[0] = base
    tiles[1] = WALL
    v, u = _grid(cell)
    dot = (u - 0.5) ** 2 + (v - 0.5) ** 2 <= 0.32**2
    scale = max(1, cell // 16)
    for n in range(1, MAX_MARKERS + 1):
        t = base.copy()
        t[dot] = MARKER
        if n > 1 and cell >= 8:
            _stamp(t, _text_mask(str(n), scale), DIGIT, cell / 2, cell / 2)
        tiles[1 + n] = t
    tiles.setflags(write=False)
    return tiles


@lru_cache(maxsize=128)
def _agent_tile(cell: int, direction: int, count: int) -> np.ndarray:
    v, u = _grid(cell)
    # Triangle pointing north: apex (0.5, 0.12), base at v = 0.88 from u = 0.18 to 0.82.
    north = (v >= 0.12) & (v <= 0.88) & (np.abs(u - 0.5) <= 0.32 * (v - 0.12) / 0.76)
    mask = np.rot90(north, -direction)  # clockwise quarter turns: N, E, S, W
    tile = _tiles(cell)[0].copy()  # the agent hides the dot: a badge shows the count
    tile[mask] = AGENT
    if count:  # badge in a front corner, clear of the triangle's base
        r = max(1.0, cell * 0.2)
        far = cell - r
        cy, cx = ((r, r), (r, far), (far, far), (far, r))[direction]
        badge = (u * cell - cx) ** 2 + (v * cell - cy) ** 2 <= r**2
        tile[badge] = MARKER
        if cell >= 16:
            _stamp(tile, _text_mask(str(count), max(1, cell // 32)), DIGIT, cy, cx)
    tile.setflags(write=False)
    return tile


def render_rgb(world: KarelWorld, cell: int = 16) -> np.ndarray:
    """An ``(height*cell, width*cell, 3)`` ``uint8`` picture of ``world``."""
    if cell < 1:
        raise ValueError("cell must be >= 1 pixel")
    h, w = world.height, world.width
    walls = np.frombuffer(bytes(world.walls), dtype=np.uint8)
    counts = np.frombuffer(bytes(world.markers), dtype=np.uint8)
    codes = np.where(walls != 0, 1, np.where(counts > 0, 1 + counts.astype(np.intp), 0))
    tiles = _tiles(cell)[codes.reshape(h, w)]  # (h, w, cell, cell, 3)
    img = tiles.transpose(0, 2, 1, 3, 4).reshape(h * cell, w * cell, 3)
    r, c = divmod(world.pos, w)
    img[r * cell : (r + 1) * cell, c * cell : (c + 1) * cell] = _agent_tile(
        cell, world.dir, world.markers[world.pos]
    )
    return img
