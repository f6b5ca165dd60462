"""TopOff (LEAPS): put a second marker on every bottom-row marker and end bottom-right.

Its score depends on the agent's column as well as on the markers, so unlike the
other tasks every skill re-syncs it (in O(1), from the first incorrect cell).
"""

from __future__ import annotations

import random
from typing import Any

from pbrlang.domains.karel.args import prob_arg
from pbrlang.domains.karel.domain import KarelTask
from pbrlang.domains.karel.world import E, KarelWorld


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
    extra_args = {"marker_prob": (0.25, prob_arg("marker_prob"))}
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
