"""Harvester (LEAPS): pick up a marker from every cell."""

from __future__ import annotations

import random

from pbrlang.domains.karel.args import prob_arg
from pbrlang.domains.karel.domain import ALL_CELLS, KarelTask
from pbrlang.domains.karel.world import E, KarelWorld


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
    extra_args = {"marker_prob": (1.0, prob_arg("marker_prob"))}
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
        world = self._new_world(self._border(), markers, (h - 2, 1), E, mhot=ALL_CELLS)
        world._n0 = len(chosen)
        return world
