"""StairClimber (LEAPS): climb a diagonal staircase of walls to the marker.

The stair layout depends only on the grid size, so the task builds it once and
every initial state shares its walls and per-cell scores.
"""

from __future__ import annotations

import random
from typing import Any

from pbrlang.domains.base import BadEnvArg
from pbrlang.domains.karel.domain import KarelTask
from pbrlang.domains.karel.world import E, KarelWorld


class StairClimberWorld(KarelWorld):
    """Score 1 on the marker's cell, -1 on a cell off the stairs, 0 on the stairs."""

    __slots__ = ("goal", "_pscore")
    _SNAPSHOT_EXTRA = ("goal",)

    def _on_enter(self, p: int) -> float:  # _hot: every free cell
        if p == self.goal:
            self.done = True
            s = 1.0
        else:
            s = self._pscore[p]  # shared: 0.0 on the stairs, -1.0 off them
        r = s - self.score
        self.score = s
        return r

    def true_score(self) -> float:
        return 1.0 if self.pos == self.goal else self._pscore[self.pos]


class StairClimber(KarelTask):
    """StairClimber (LEAPS).

    Description: a diagonal staircase of walls (two cells thick) rises from the
    bottom-left to the top-right of a 12x12 box.  The agent starts on a stair cell
    facing East; a single marker lies on a higher stair cell.  Climb to the marker.

    Actions: move, turnLeft, turnRight, pickUp(marker), put(marker).

    Predicates: frontIsClear, leftIsClear, rightIsClear, present(marker).

    Reward: the score is 1 on the marker's cell, -1 on any cell off the stairs (LEAPS
    ``agent_valid_positions``: the two cells above each stair), 0 otherwise; each step
    is rewarded with the change of the score.  As in LEAPS the -1 lasts only while the
    agent is off the stairs (stepping back on gives it back).

    Termination: reaching the marker (LEAPS ``done``); the skill-call horizon
    (default 10 x side = 120 for 12x12; LEAPS caps demonstrations at 100 actions).

    Source: LEAPS ``generate_single_state_stair_climber`` and
    ``_get_stairClimber_task_reward``.  Agent and marker cells are two distinct
    random entries of the stair cells sorted by column, the agent on the lower one.
    """

    world_cls = StairClimberWorld
    gym_name = "StairClimber"
    id = "karel-stairclimber"
    min_size = 5

    def __init__(self, **env_args: Any) -> None:
        super().__init__(**env_args)
        self._layout()  # validates the size too

    def _layout(self) -> None:
        h, w = self.height, self.width
        walls = self._border()
        valid: set[tuple[int, int]] = set()
        init: set[tuple[int, int]] = set()

        def interior(r: int, c: int) -> bool:
            return 0 < r < h - 1 and 0 < c < w - 1

        c, r = 2, h - 1
        while r > 0 and c < w:
            walls[r * w + c] = walls[(r - 1) * w + c] = 1
            for cell, is_init in (((r - 1, c - 1), True), ((r - 2, c - 1), False), ((r - 2, c), True)):
                if interior(*cell):
                    valid.add(cell)
                    if is_init:
                        init.add(cell)
            c += 1
            r -= 1
        # Later stair walls never cover earlier stair cells on a square grid; on other
        # shapes drop any that did.
        valid = {x for x in valid if not walls[x[0] * w + x[1]]}
        self._init_cells = sorted((x for x in init if x in valid), key=lambda x: x[1])
        if len(self._init_cells) < 2:
            raise BadEnvArg(f"{self.id}: a {h}x{w} grid leaves fewer than 2 stair cells")
        self._walls = bytes(walls)
        pscore = [-1.0] * (h * w)
        for r0, c0 in valid:
            pscore[r0 * w + c0] = 0.0
        self._pscore = tuple(pscore)
        self._hot = bytes(0 if x else 1 for x in walls)

    def _generate(self, rng: random.Random) -> StairClimberWorld:
        n = len(self._init_cells)
        a = b = 0
        while a == b:
            a, b = rng.randrange(n), rng.randrange(n)
        agent, goal = self._init_cells[min(a, b)], self._init_cells[max(a, b)]
        w = self.width
        markers = bytearray(self.height * w)
        g = goal[0] * w + goal[1]
        markers[g] = 1
        world = self._new_world(bytearray(self._walls), markers, agent, E, hot=self._hot)
        world.goal = g
        world._pscore = self._pscore
        return world
