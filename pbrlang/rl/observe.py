"""Observations for :class:`pbrlang.rl.env.TaskEnv` that cost little beside a skill call.

A Karel skill call takes under half a microsecond; building a numpy array from the world
takes ten times as long, so an adapter that builds one per step spends its time there.
Gymnasium wants a new array from every call (``check_env`` tests it), so each observation
is a copy, but of an array that is already there:

* ``abs``: one array per bit pattern of α(σ) (a task has few), copied;
* ``raw`` on Karel: the tensor updated in place where the step changed the world, copied;
* ``raw`` elsewhere: the domain's :meth:`~pbrlang.domains.base.Domain.observation`.

The ``*Rows`` classes write the same values into the rows of one ``(N, ...)`` array for
:class:`pbrlang.rl.vecenv.TaskVecEnv`, which copies the whole array once per step:
``write(i, world)`` makes row ``i`` anew, ``update(worlds, first)`` brings rows
``first, first + 1, ...`` up to date after a step of those worlds.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from pbrlang.domains.base import Domain


class AbsObserver:
    """α(σ)'s bits at positions ``bits`` as an int8 0/1 vector, one array per pattern."""

    MEMO_ENTRIES = 1 << 16

    def __init__(self, alpha: Callable[[Any], int], bits: list[int]):
        self.alpha, self.bits = alpha, bits
        self.memo: dict[int, np.ndarray] = {}

    def reset(self, world: Any) -> np.ndarray:
        return self(world)

    def __call__(self, world: Any) -> np.ndarray:
        key = self.alpha(world)
        obs = self.memo.get(key)
        if obs is None:
            obs = np.array([key >> i & 1 for i in self.bits], dtype=np.int8)
            if len(self.memo) < self.MEMO_ENTRIES:
                self.memo[key] = obs
        return obs.copy()


class DomainObserver:
    """The domain's own state tensor as uint8."""

    def __init__(self, domain: Domain):
        self.domain = domain

    def reset(self, world: Any) -> np.ndarray:
        return self(world)

    def __call__(self, world: Any) -> np.ndarray:
        obs = np.asarray(self.domain.observation(world))
        return obs.view(np.uint8) if obs.dtype == np.bool_ else obs.astype(np.uint8, copy=False)


class KarelObserver:
    """LEAPS's ``H x W x 16`` Karel tensor, the values of :meth:`KarelWorld.observation`,
    kept up to date in place: a step touches the agent's old and new cell (a marker change
    elsewhere, or a door opening, rebuilds the grid)."""

    def __init__(self, channels: int):
        self.channels = channels

    def reset(self, world: Any) -> np.ndarray:
        h, w = world.height, world.width
        self.walls, self.markers = bytearray(world.walls), bytearray(world.markers)
        self.current = np.zeros((h, w, self.channels), dtype=np.uint8)
        self.cells = self.current.reshape(h * w, self.channels)
        self._grid()
        self.pos, self.dir = world.pos, world.dir
        self.cells[self.pos, self.dir] = 1
        return self.current.copy()

    def _grid(self) -> None:
        cells, n = self.cells, len(self.cells)
        cells[:, 4:] = 0
        cells[np.arange(n), 5 + np.frombuffer(self.markers, dtype=np.uint8)] = 1
        cells[:, 4] = np.frombuffer(self.walls, dtype=np.uint8)

    def __call__(self, world: Any) -> np.ndarray:
        pos, d, markers, cells = world.pos, world.dir, world.markers, self.cells
        if markers[pos] != self.markers[pos]:  # a pick-up or put, on the agent's cell
            cells[pos, 5 + self.markers[pos]] = 0
            cells[pos, 5 + markers[pos]] = 1
            self.markers[pos] = markers[pos]
        if markers != self.markers or world.walls != self.walls:
            self.markers[:], self.walls[:] = markers, world.walls
            self._grid()
        if pos != self.pos or d != self.dir:
            cells[self.pos, self.dir] = 0
            cells[pos, d] = 1
            self.pos, self.dir = pos, d
        return self.current.copy()


def raw_observer(domain: Domain, world: Any):
    """The fastest observer that gives ``domain.observation``'s values for ``world``."""
    from pbrlang.domains.karel.world import NUM_CHANNELS, KarelWorld

    if (isinstance(world, KarelWorld) and type(domain).observation is Domain.observation
            and type(world).observation is KarelWorld.observation):
        return KarelObserver(NUM_CHANNELS)
    return DomainObserver(domain)


class AbsRows:
    """α(σ)'s bits of N worlds into the rows of an ``(N, k)`` int8 array: each bit pattern's
    row kept as bytes (a task has few) and copied into place through a memoryview.  A numpy
    operation on all rows at once cost more than that at 16 worlds (measured: numpy's few
    microseconds a call)."""

    def __init__(self, alpha: Callable[[Any], int], bits: list[int], out: np.ndarray):
        self.alpha, self.bits, self.width = alpha, bits, out.shape[1]
        self.flat = memoryview(out).cast("B")
        self.memo: dict[int, bytes] = {}

    def _row(self, key: int) -> bytes:
        row = bytes(key >> i & 1 for i in self.bits)
        if len(self.memo) < AbsObserver.MEMO_ENTRIES:
            self.memo[key] = row
        return row

    def write(self, i: int, world: Any) -> None:
        self.update([world], i)

    def update(self, worlds: list, first: int = 0) -> None:
        flat, get, width = self.flat, self.memo.get, self.width
        at = first * width
        for key in map(self.alpha, worlds):
            row = get(key)
            flat[at:at + width] = row if row is not None else self._row(key)
            at += width


class KarelRows:
    """Karel tensors of N worlds, each kept up to date in its row by :class:`KarelObserver`'s
    rule: a step touches the agent's old and new cell (a marker change elsewhere, or a door
    opening, rebuilds that grid).

    ``out`` is the contiguous ``(N, ...)`` array, ``rows`` its rows as ``H x W x 16`` views
    (channels last or first, any dtype).  One loop does all rows, setting single entries
    through a flat memoryview at a computed index: a :class:`KarelObserver` method call per
    world made the observation twice as slow (measured)."""

    def __init__(self, channels: int, out: np.ndarray, rows: list[np.ndarray]):
        h, w, c = rows[0].shape
        size = out.itemsize
        self.flat = memoryview(np.reshape(out, -1, copy=False))  # raises rather than copy
        self.base = [(row.ctypes.data - out.ctypes.data) // size for row in rows]
        self.stride = rows[0].strides[1] // size
        """From one cell to the next in the flat array (a row of cells is W of them)."""
        self.channel = [k * rows[0].strides[2] // size for k in range(c)]
        self.cells = [np.reshape(row, (h * w, c), copy=False) for row in rows]
        self.markers = [bytearray()] * len(rows)
        self.walls = [bytearray()] * len(rows)
        self.agent = [0] * len(rows)
        """The flat index of each world's agent entry (its cell, its heading's channel)."""

    def write(self, i: int, world: Any) -> None:
        self.markers[i], self.walls[i] = bytearray(world.markers), bytearray(world.walls)
        self.cells[i][:, :4] = 0
        self._grid(i)
        self.agent[i] = agent = self.base[i] + world.pos * self.stride + self.channel[world.dir]
        self.flat[agent] = 1

    def _grid(self, i: int) -> None:
        cells = self.cells[i]
        cells[:, 4:] = 0
        cells[np.arange(len(cells)), 5 + np.frombuffer(self.markers[i], dtype=np.uint8)] = 1
        cells[:, 4] = np.frombuffer(self.walls[i], dtype=np.uint8)

    def update(self, worlds: list, first: int = 0) -> None:
        flat, base, stride, channel, agents = self.flat, self.base, self.stride, self.channel, self.agent
        for i, world in enumerate(worlds, first):
            pos, markers, known = world.pos, world.markers, self.markers[i]
            at = base[i] + pos * stride
            if markers != known:
                if markers[pos] != known[pos]:  # a pick-up or put, on the agent's cell
                    flat[at + channel[5 + known[pos]]] = 0
                    flat[at + channel[5 + markers[pos]]] = 1
                    known[pos] = markers[pos]
                if markers != known:
                    known[:] = markers
                    self._grid(i)
            if world.walls != self.walls[i]:
                self.walls[i][:] = world.walls
                self._grid(i)
            agent = at + channel[world.dir]
            if agent != agents[i]:
                flat[agents[i]] = 0
                flat[agent] = 1
                agents[i] = agent


class DomainRows:
    """The domain's state tensor of each world, written into its row."""

    def __init__(self, domain: Domain, rows: list[np.ndarray]):
        self.domain, self.rows = domain, rows

    def write(self, i: int, world: Any) -> None:
        self.rows[i][...] = np.asarray(self.domain.observation(world))

    def update(self, worlds: list, first: int = 0) -> None:
        for i, world in enumerate(worlds, first):
            self.write(i, world)


def rows_observer(observer: Any, domain: Domain, out: np.ndarray, rows: list[np.ndarray]):
    """The batch form of a TaskEnv's ``observer``: ``out`` is the ``(N, ...)`` array, ``rows``
    its rows in the observer's own layout (``H x W x C`` views of a channels-first batch)."""
    if isinstance(observer, AbsObserver):
        return AbsRows(observer.alpha, observer.bits, out)
    if isinstance(observer, KarelObserver):
        return KarelRows(observer.channels, out, rows)
    return DomainRows(domain, rows)
