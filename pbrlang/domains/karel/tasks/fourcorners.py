"""FourCorners (LEAPS): put one marker in each corner of an empty box."""

from __future__ import annotations

import random

from pbrlang.domains.karel.domain import ALL_CELLS, KarelTask
from pbrlang.domains.karel.world import E, KarelWorld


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
        world = self._new_world(self._border(), bytearray(h * w), (h - 2, 2), E, mhot=ALL_CELLS)
        world._corners = (w + 1, w + w - 2, (h - 2) * w + 1, (h - 2) * w + w - 2)
        return world
