"""CleanHouse (LEAPS): pick up the ten markers by the walls of LEAPS's fixed house.

The map is fixed, so the task finds the candidate trash cells once and each
initial state only draws ten of them.
"""

from __future__ import annotations

import random
from typing import Any

from pbrlang.domains.karel.domain import KarelTask
from pbrlang.domains.karel.world import S, KarelWorld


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


_MAP = (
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
_START = (1, 13)
_DUMPSTER = (2, 12)  # 2 markers next to the entrance ("end condition")
_EXCLUDED = {(1, 13), (2, 12), (3, 10), (4, 11), (5, 11), (6, 10)}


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
        walls = bytearray(1 if ch == "#" else 0 for row in _MAP for ch in row)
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
        self._candidates = sorted(cands - _EXCLUDED)

    def _generate(self, rng: random.Random) -> CleanHouseWorld:
        h, w = self.height, self.width
        chosen = rng.sample(self._candidates, 10)
        markers = bytearray(h * w)
        markers[_DUMPSTER[0] * w + _DUMPSTER[1]] = 2
        targets = tuple(sorted(r * w + c for r, c in chosen))
        mhot = bytearray(h * w)
        for t in targets:
            markers[t] = 1
            mhot[t] = 1
        world = self._new_world(bytearray(self._walls), markers, _START, S, mhot=bytes(mhot))
        world.targets = targets
        world._clean = 0
        return world
