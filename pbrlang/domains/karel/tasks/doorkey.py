"""DoorKey (HPRL's Karel-Hard, the paper's Fig. 2): carry the key through the door to the target."""

from __future__ import annotations

import random

from pbrlang.domains.karel.domain import ALL_CELLS, KarelTask
from pbrlang.domains.karel.world import E, KarelWorld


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


_DOORS = ((2, 4), (3, 4))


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
        world = self._new_world(walls, markers, agent, E, mhot=ALL_CELLS)
        world.key = key[0] * w + key[1]
        world.target = target[0] * w + target[1]
        world.doors = tuple(r * w + c for r, c in _DOORS)
        world.door_open = False
        return world
