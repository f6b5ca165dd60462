"""The paper's MiniGrid tasks (§5.2, Fig. 20) on the Farama ``minigrid`` package.

FindObject and MultiRoom with open doors are the intermediate tasks the paper
names; the other six are MiniGrid's own environments.  Their worlds are
MiniGrid's, rewarded by MiniGrid's own success.  The reward-defined curriculum
steps built on them are in :mod:`.handwritten`.  :data:`PAPER_ENVS` names the ids
whose start states and rewards are the environments' own: the only ones the
reward-honest curriculum (``tasks/minigrid/curriculum.toml``) may use, varied only
through their env args.
"""

from __future__ import annotations

from pbrlang.domains.minigrid.domain import MiniGridTask, Values

GRID = range(4, 65)
"""Grid sizes: at least the smallest room MiniGrid places an agent and a goal in, at most 64."""
POSITIVE = Values(range(1, 2**63))
"""A count that MiniGrid caps by itself (more crossings than the grid has rivers)."""


class FindObject(MiniGridTask):
    """FindObject: one walled room, agent and goal at random cells (the paper's first curriculum task)."""

    ARGS = {"size": Values(GRID)}

    def make_env(self, size=8, max_steps=None):
        from minigrid.core.grid import Grid
        from minigrid.core.mission import MissionSpace
        from minigrid.core.world_object import Goal
        from minigrid.minigrid_env import MiniGridEnv

        class Env(MiniGridEnv):
            def __init__(self):
                super().__init__(mission_space=MissionSpace(mission_func=lambda: "get to the green goal square"),
                                 grid_size=size, max_steps=max_steps or 4 * size * size)

            def _gen_grid(self, width, height):
                self.grid = Grid(width, height)
                self.grid.wall_rect(0, 0, width, height)
                self.place_obj(Goal())
                self.place_agent()
                self.mission = "get to the green goal square"

        return Env()


_CROSSING_ARGS = {"size": Values(range(5, 64, 2), "MiniGrid's crossings need an odd size"),
                  "num_crossings": POSITIVE}


class Crossing(MiniGridTask):
    """SimpleCrossing: reach the goal across walls with one gap each (MiniGrid-SimpleCrossingS9N1)."""

    ARGS = _CROSSING_ARGS

    def make_env(self, size=9, num_crossings=1, max_steps=None):
        from minigrid.core.world_object import Wall
        from minigrid.envs.crossing import CrossingEnv

        return CrossingEnv(size=size, num_crossings=num_crossings, obstacle_type=Wall, max_steps=max_steps)


class LavaCrossing(MiniGridTask):
    """LavaCrossing: reach the goal across lava rivers; lava ends the episode (MiniGrid-LavaCrossingS9N1)."""

    ARGS = _CROSSING_ARGS

    def make_env(self, size=9, num_crossings=1, max_steps=None):
        from minigrid.core.world_object import Lava
        from minigrid.envs.crossing import CrossingEnv

        return CrossingEnv(size=size, num_crossings=num_crossings, obstacle_type=Lava, max_steps=max_steps)


_ROOMS_WHY = "MiniGrid's own MultiRoom ids go up to 6 rooms of size 10; past that its 25x25 grid may never fit them"


class MultiRoom(MiniGridTask):
    """MultiRoom: rooms in a chain joined by closed doors; the goal is in the last (MiniGrid-MultiRoom-N2-S4)."""

    ARGS = {"num_rooms": Values(range(1, 7), _ROOMS_WHY), "max_room_size": Values(range(4, 11), _ROOMS_WHY)}
    OPEN_DOORS = False

    def make_env(self, num_rooms=2, max_room_size=4, max_steps=None):
        from minigrid.envs.multiroom import MultiRoomEnv

        open_doors = self.OPEN_DOORS

        class Env(MultiRoomEnv):
            def _gen_grid(self, width, height):
                super()._gen_grid(width, height)
                if open_doors:  # the door-less curriculum step: every door stands open
                    for obj in self.grid.grid:
                        if obj is not None and obj.type == "door":
                            obj.is_open = True

        kwargs = {} if max_steps is None else {"max_steps": max_steps}
        return Env(minNumRooms=num_rooms, maxNumRooms=num_rooms, maxRoomSize=max_room_size, **kwargs)


class OpenMultiRoom(MultiRoom):
    """MultiRoom with every door open: the curriculum's door-less step (paper §5.2)."""

    OPEN_DOORS = True


class LockedRoom(MiniGridTask):
    """LockedRoom: fetch the key from one room to unlock the room with the goal (MiniGrid-LockedRoom)."""

    # MiniGrid sizes the east rooms like the west ones and every row of rooms size // 3 + 1
    # high: unless size is odd and one more than a multiple of 3, the last rooms overlap
    # the outer wall, and a key or goal placed there is off the map
    ARGS = {"size": Values(range(13, 62, 6), "6k + 1: for other sizes MiniGrid lays rooms over the outer wall")}

    def make_env(self, size=19, max_steps=None):
        from minigrid.envs.lockedroom import LockedRoomEnv

        return LockedRoomEnv(size=size, max_steps=max_steps)


class DoorKey(MiniGridTask):
    """DoorKey: pick up the key, unlock the door, reach the goal (MiniGrid-DoorKey-8x8)."""

    ARGS = {"size": Values(range(5, 65), "MiniGrid splits the room by a wall with a door")}

    def make_env(self, size=8, max_steps=None):
        from minigrid.envs.doorkey import DoorKeyEnv

        return DoorKeyEnv(size=size, max_steps=max_steps)


class UnlockPickup(MiniGridTask):
    """UnlockPickup: unlock the door and pick up the box behind it (MiniGrid-UnlockPickup)."""

    ARGS = {"room_size": Values(range(4, 33), "two rooms side by side: a grid of at most 63 cells across")}

    def make_env(self, room_size=6, max_steps=None):
        from minigrid.core.constants import COLOR_NAMES
        from minigrid.core.mission import MissionSpace
        from minigrid.core.roomgrid import RoomGrid
        from minigrid.envs.unlockpickup import UnlockPickupEnv

        class Env(UnlockPickupEnv):
            def __init__(self):  # MiniGrid fixes room_size = 6; the rest is UnlockPickupEnv's
                RoomGrid.__init__(self, mission_space=MissionSpace(mission_func=self._gen_mission,
                                                                   ordered_placeholders=[COLOR_NAMES]),
                                  num_rows=1, num_cols=2, room_size=room_size,
                                  max_steps=max_steps or 8 * room_size**2)

        return Env()


PAPER_ENVS: dict[str, type[MiniGridTask]] = {
    "minigrid-findobject": FindObject,
    "minigrid-crossing": Crossing,
    "minigrid-lavacrossing": LavaCrossing,
    "minigrid-multiroom": MultiRoom,
    "minigrid-lockedroom": LockedRoom,
    "minigrid-doorkey": DoorKey,
    "minigrid-unlockpickup": UnlockPickup,
}
"""The paper's environments by registry id: MiniGrid's start states and success, nothing
written for a sub-goal (not OpenMultiRoom, whose start opens the doors).  A variant of
one is the same id with other env args (a smaller room, fewer rooms)."""
