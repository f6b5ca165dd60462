"""Observations for :class:`pbrlang.rl.env.TaskEnv` that cost little beside a skill call.

A Karel skill call takes under half a microsecond; building a numpy array from the world
takes ten times as long, so an adapter that builds one per step spends its time there.
Gymnasium wants a new array from every call (``check_env`` tests it), so each observation
is a copy, but of an array that is already there:

* ``abs``: one array per bit pattern of α(σ) (a task has few), copied;
* ``raw`` on Karel: the tensor updated in place where the step changed the world, copied;
* ``raw`` elsewhere: the domain's :meth:`~pbrlang.domains.base.Domain.observation`.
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
