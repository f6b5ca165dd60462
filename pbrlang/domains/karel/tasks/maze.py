"""Maze (LEAPS randomMaze): find the marker in a random perfect maze."""

from __future__ import annotations

import random

from pbrlang.domains.base import BadEnvArg
from pbrlang.domains.karel.args import choice_arg
from pbrlang.domains.karel.domain import ALL_CELLS, KarelTask
from pbrlang.domains.karel.world import E, KarelWorld


class MazeWorld(KarelWorld):
    """Score 1 on reaching the marker's cell (episode ends); -1 while the world holds
    more markers than at the start (the paper's penalty for an extra marker)."""

    __slots__ = ("goal", "_base_total")
    _SNAPSHOT_EXTRA = ("goal",)

    def _on_enter(self, p: int) -> float:  # _hot: the goal cell only
        self.done = True
        s = -1.0 if self.total > self._base_total else 1.0
        r = s - self.score
        self.score = s
        return r

    def _rescore(self, p: int) -> float:  # _mhot: every cell
        s = -1.0 if self.total > self._base_total else (1.0 if self.pos == self.goal else 0.0)
        r = s - self.score
        self.score = s
        return r

    _on_pick = _on_put = _rescore

    def true_score(self) -> float:
        if sum(self.markers) > self._base_total:
            return -1.0
        return 1.0 if self.pos == self.goal else 0.0


class Maze(KarelTask):
    """Maze (LEAPS randomMaze).

    Description: an 8x8 grid carved into a random perfect maze (LEAPS's randomized
    iterative DFS over the cells two apart, from the bottom-left cell); one marker
    on a random free cell.  The agent starts at the bottom-left facing East.  Find
    the marker.  LEAPS's DFS carves into every unvisited neighbour of a popped cell,
    so 8x8 has only 6 layouts; env arg ``maze_algorithm="backtracker"`` carves one
    neighbour at a time (the textbook recursive backtracker, more varied mazes).

    Actions: move, turnLeft, turnRight, pickUp(marker), put(marker).

    Predicates: frontIsClear, leftIsClear, rightIsClear, present(marker).

    Reward: the score is 1 on the marker's cell and -1 while the world holds more
    markers than at the start (the paper: "-1 if the agent attempts to place an
    extra marker"), 0 otherwise; each step is rewarded with the change.

    Termination: reaching the marker's cell (LEAPS ``done``; the score is then 1, or
    -1 after an extra marker); the horizon (default 4 x h x w = 256 for 8x8; LEAPS
    caps demonstrations at 100 actions).

    Source: LEAPS ``generate_single_state_random_maze`` and
    ``_get_randomMaze_task_reward``.  Deviation: the marker is never placed under
    the agent's start (LEAPS allows it, giving a solved zero-step episode).
    """

    world_cls = MazeWorld
    gym_name = "Maze"
    id = "karel-maze"
    default_height = 8
    default_width = 8
    extra_args = {"maze_algorithm": ("leaps", choice_arg("maze_algorithm", ("leaps", "backtracker")))}
    maze_algorithm: str

    @classmethod
    def default_horizon(cls, height: int, width: int) -> int:
        return 4 * height * width

    def _generate(self, rng: random.Random) -> MazeWorld:
        h, w = self.height, self.width
        walls = bytearray(b"\x01" * (h * w))
        start = (h - 2, 1)
        visited = bytearray(h * w)

        def neighbors(r: int, c: int) -> list[tuple[int, int]]:
            out = []
            if r - 2 > 0:
                out.append((r - 2, c))
            if r + 2 < h - 1:
                out.append((r + 2, c))
            if c - 2 > 0:
                out.append((r, c - 2))
            if c + 2 < w - 1:
                out.append((r, c + 2))
            return out

        walls[start[0] * w + start[1]] = 0
        visited[start[0] * w + start[1]] = 1
        stack = [start]
        # LEAPS's iterative DFS has no ``break``: a popped cell carves into *every*
        # unvisited neighbour at once (on 8x8 only 6 layouts arise).  "backtracker"
        # is the textbook version that carves into one random neighbour at a time.
        one = self.maze_algorithm == "backtracker"
        while stack:
            cur = stack.pop()
            nbs = neighbors(*cur)
            rng.shuffle(nbs)
            for nb in nbs:
                q = nb[0] * w + nb[1]
                if not visited[q]:
                    stack.append(cur)
                    walls[((cur[0] + nb[0]) // 2) * w + (cur[1] + nb[1]) // 2] = 0
                    walls[q] = 0
                    visited[q] = 1
                    stack.append(nb)
                    if one:
                        break
        s = start[0] * w + start[1]
        free = [p for p in range(h * w) if not walls[p] and p != s]
        if not free:
            raise BadEnvArg(f"{self.id}: a {h}x{w} grid has no room for the marker")
        goal = free[rng.randrange(len(free))]
        markers = bytearray(h * w)
        markers[goal] = 1
        hot = bytearray(h * w)
        hot[goal] = 1
        world = self._new_world(walls, markers, start, E, hot=bytes(hot), mhot=ALL_CELLS)
        world.goal = goal
        world._base_total = 1
        return world
