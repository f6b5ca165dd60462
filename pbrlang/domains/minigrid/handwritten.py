"""The hand-written MiniGrid curriculum: reward-defined steps on the paper's tasks' worlds.

Each step is one of the paper's tasks (:mod:`.tasks`) with a subgoal (:mod:`.subgoal`) in
place of MiniGrid's own success and, for some, a ``prepare`` that changes the
start (the key already in hand, the agent in front of a door).  Their programs
become the library procedures that ``tasks/minigrid/curriculum-handwritten.toml`` builds the
key tasks from (MultiRoom's doors, DoorKey, UnlockPickup, LockedRoom's room sweep).
This module is the curriculum's only MiniGrid code: a curriculum made another way
needs none of it.
"""

from __future__ import annotations

from dataclasses import dataclass

from pbrlang.domains.minigrid.dsl import is_object
from pbrlang.domains.minigrid.subgoal import Event, Held
from pbrlang.domains.minigrid.tasks import DoorKey, LockedRoom, MultiRoom, UnlockPickup
from pbrlang.domains.minigrid.world import PICKUP, STEPS, TOGGLE

# ----- subgoals -------------------------------------------------------------------------


@dataclass(frozen=True)
class PickUp(Event):
    """Done on picking up an object of this name."""

    obj: str

    def met(self, world, action, before):
        return action == PICKUP and is_object(world.env.carrying, self.obj)


@dataclass(frozen=True)
class Opens(Event):
    """Done on toggling a door of this kind (``closedDoor``, ``lockedDoor``) open."""

    door: str

    def before(self, world, action):
        if action != TOGGLE:
            return None
        front = world.cell("front")
        return front if is_object(front, self.door) else None

    def met(self, world, action, before):
        return before is not None and before.is_open


@dataclass(frozen=True)
class Faces(Event):
    """Done on an action that leaves the agent facing an object of this name."""

    obj: str

    def met(self, world, action, before):
        return is_object(world.cell("front"), self.obj)


@dataclass(frozen=True)
class KeyDropped(Event):
    """Done with free hands, facing UnlockPickup's open door (at ``env.door_pos``) from before it."""

    def met(self, world, action, before):
        env = world.env
        x, y = env.door_pos
        return (env.carrying is None and tuple(env.agent_pos) == (x - 1, y) and env.agent_dir == 0
                and env.grid.get(x, y).is_open)


@dataclass(frozen=True)
class ShutIn(Event):
    """Done with the box picked up (it can stand right behind the door), or with the
    agent past the door at ``env.door_pos`` (east of it), the door shut, the hands free
    and the box still there (``toggle`` on a box destroys it): in UnlockPickup's box
    room, closed like DoorKey's key room."""

    def met(self, world, action, before):
        env = world.env
        box = env.obj
        if env.carrying is box:
            return True
        x, y = env.door_pos
        return (env.carrying is None and env.agent_pos[0] > x and not env.grid.get(x, y).is_open
                and env.grid.get(*box.cur_pos) is box)


@dataclass(frozen=True)
class AtTarget(Held):
    """At one of ``env.targets``, (cell, direction) pairs, where the run ends: the sweep's steps."""

    def met(self, world, action, before):
        env = world.env
        return (tuple(env.agent_pos), env.agent_dir) in env.targets


@dataclass(frozen=True)
class Visited(Held):
    """LockedRoom's room looked through, where the run ends: the key picked up and the
    agent still facing the cell it lay in (``env.key_cell``: a look that walks on after
    the pick-up can end where a look through an empty room ends, and the caller could
    not tell them apart); or, when the room behind the faced door has no key
    (``env.key_behind``), the agent at one of ``env.targets`` after it has stood at the
    room's far end (``env.far``; ``env.looked`` remembers it)."""

    def met(self, world, action, before):
        env = world.env
        if tuple(env.agent_pos) == env.far:
            env.looked = True
        if is_object(env.carrying, "key"):
            (x, y), (dx, dy) = env.agent_pos, STEPS[env.agent_dir]
            return (x + dx, y + dy) == env.key_cell
        return not env.key_behind and env.looked and (tuple(env.agent_pos), env.agent_dir) in env.targets


# ----- prepared starts ----------------------------------------------------------------------


def _carry(env, i: int) -> None:
    """Put the object in grid cell ``i`` into the agent's hand (a step's prepared start)."""
    obj = env.grid.grid[i]
    env.grid.grid[i], env.carrying = None, obj
    obj.cur_pos = (-1, -1)  # as MiniGrid marks a carried object


def _carry_key(env) -> None:
    """Put the (one) key on the grid into the agent's hand."""
    for i, obj in enumerate(env.grid.grid):
        if obj is not None and obj.type == "key":
            _carry(env, i)


# ----- the steps ---------------------------------------------------------------------------


class MultiRoomOpenDoor(MultiRoom):
    """MultiRoom up to opening a closed door: the curriculum's door-opening step."""

    SUBGOAL = Opens("closedDoor")


class DoorKeyGetKey(DoorKey):
    """DoorKey up to picking up the key: the curriculum's key-fetching step."""

    SUBGOAL = PickUp("key")


class DoorKeyFaceDoor(DoorKey):
    """DoorKey with the key already in hand, up to facing the locked door: the
    door-finding step.  (On the floor, the key lies in the one cell the door can be
    faced from in 8% of the worlds, and in the way along the walls in more.)"""

    SUBGOAL = Faces("lockedDoor")

    def prepare(self, env) -> None:
        _carry_key(env)


class DoorKeyUnlock(DoorKey):
    """DoorKey up to opening the locked door: the curriculum's door-unlocking step."""

    SUBGOAL = Opens("lockedDoor")


class LockedRoomGetKey(LockedRoom):
    """LockedRoom up to picking up the key (it lies in one of the unlocked rooms)."""

    SUBGOAL = PickUp("key")


class LockedRoomUnlock(LockedRoom):
    """LockedRoom up to opening the locked room's door."""

    SUBGOAL = Opens("lockedDoor")


class LockedRoomLook(LockedRoom):
    """LockedRoom from the hallway cell in front of an unlocked room's door, open, facing
    it, up to having looked through that room: the key picked up if it is there,
    otherwise standing at the far end of the room's middle row (the side predicates see
    the whole room only from there).  The faced door is the key room's in half of the
    worlds."""

    SUBGOAL = Visited()
    VISIT = False
    """The room-visiting step: the faced door shut, and it may be the locked one."""
    KEY_SHARE = 0.5
    """The share of worlds whose faced door is the key room's."""

    def prepare(self, env) -> None:
        rng = env.np_random
        key_room = next(r for r in env.rooms if _room_holds(r, env.grid, "key"))
        others = [r for r in env.rooms if r is not key_room and (self.VISIT or not r.locked)]
        room = key_room if rng.random() < self.KEY_SHARE else others[rng.integers(len(others))]
        (x, y), west = room.doorPos, _is_west(env, room)
        env.agent_pos, env.agent_dir = _before_door(env, room)
        env.grid.get(x, y).is_open = not self.VISIT
        opposite = next(r for r in env.rooms if r.doorPos[1] == y and r is not room)
        door = env.grid.get(*opposite.doorPos)
        if not door.is_locked and rng.random() < 0.5:
            door.is_open = True  # as it is once its room has been visited
        env.faced, env.far = (x, y), (room.top[0] + 1 if west else room.top[0] + room.size[0] - 2, y)
        env.key_behind, env.looked = room is key_room, room.locked  # a locked room is not entered
        _, env.key_cell = _find_key(env.grid)
        env.targets = self.targets(env, opposite)

    def targets(self, env, opposite) -> frozenset:
        """Where the agent must end when the room has no key: (cell, direction) pairs."""
        return frozenset((env.far, d) for d in range(4))


class LockedRoomVisit(LockedRoomLook):
    """LockedRoom from the same start as the looking step, the locked door too, up to
    having visited the room: the key picked up if it is there, otherwise back in the
    hallway in front of the opposite door, facing it (the curriculum's room-visiting
    step); a pair of rooms is visited by two calls."""

    VISIT = True
    KEY_SHARE = 1 / 6  # the faced room is any of the six, as in a sweep

    def targets(self, env, opposite) -> frozenset:
        return frozenset({_before_door(env, opposite)})


class LockedRoomBack(LockedRoomVisit):
    """LockedRoom from where looking through a room without the key leaves the agent (the
    far end of its middle row, facing the far wall; or, for the locked room, in front of
    its door, facing it) up to standing in the hallway in front of the opposite door,
    facing it: the way back of a visit."""

    KEY_SHARE = 0.0  # a room with the key is not walked back out of

    def prepare(self, env) -> None:
        super().prepare(env)
        door = env.grid.get(*env.faced)
        if not door.is_locked:
            door.is_open = True
            env.agent_pos = env.far  # facing the far wall, as the room's look leaves the agent
        env.key_behind, env.looked = False, True


class LockedRoomCorner(LockedRoom):
    """LockedRoom from MiniGrid's start up to standing in a corner of the hallway, facing
    the way a walker that turns left at walls goes round it (west in the north-west
    corner, south in the south-west, and so on)."""

    SUBGOAL = AtTarget()

    def prepare(self, env) -> None:
        rows = _door_rows(env)
        west, east = _hallway(env)
        top, bottom = rows[0] - 2, rows[-1] + 2
        env.targets = frozenset({((west, top), 2), ((west, bottom), 1), ((east, bottom), 0), ((east, top), 3)})


class LockedRoomStart(LockedRoom):
    """LockedRoom from MiniGrid's start up to facing, from the hallway, the west door of
    the first row of rooms or the east door of the last (the curriculum's sweep start:
    from there the row-advancing step, always to the left, meets every row)."""

    SUBGOAL = AtTarget()

    def prepare(self, env) -> None:
        rows = _door_rows(env)
        west, east = _hallway(env)
        env.targets = frozenset({((west, rows[0]), 2), ((east, rows[-1]), 0)})


class LockedRoomNext(LockedRoom):
    """LockedRoom from the hallway cell in front of a west door (an east one), facing it,
    with the rooms of its row and the rows above (below) visited and their doors open, up
    to facing the door on the same side of the next row down (up): the curriculum's
    row-advancing step."""

    SUBGOAL = AtTarget()

    def prepare(self, env) -> None:
        rng = env.np_random
        rows = _door_rows(env)
        west, east = _hallway(env)
        side = rng.random() < 0.5
        i = int(rng.integers(len(rows) - 1))
        row, to = (rows[i], rows[i + 1]) if side else (rows[-1 - i], rows[-2 - i])
        for room in env.rooms:
            door = env.grid.get(*room.doorPos)
            seen = room.doorPos[1] <= row if side else room.doorPos[1] >= row
            if seen and not door.is_locked:
                door.is_open = True
        x, d = (west, 2) if side else (east, 0)
        env.agent_pos, env.agent_dir = (x, row), d
        env.targets = frozenset({((x, to), d)})


class LockedRoomLeave(LockedRoom):
    """LockedRoom with the key just picked up, facing the cell it lay in, where a look
    along the room's middle row leaves the agent (in the key's column, between the key
    and the middle row; in the middle row, on the door's side of the key), that room's
    door open and the other unlocked ones open or shut at random (as a sweep leaves
    them), up to facing the door from inside the room: the room-leaving step."""

    SUBGOAL = AtTarget()

    def prepare(self, env) -> None:
        room, (kx, ky) = _key_in_hand(env)
        row = room.doorPos[1]
        hallward = 0 if _is_west(env, room) else 2
        if ky == row:
            (dx, dy), d = STEPS[hallward], (hallward + 2) % 4
        else:
            (dx, dy), d = ((0, 1), 3) if ky < row else ((0, -1), 1)
        env.agent_pos, env.agent_dir = (kx + dx, ky + dy), d
        env.targets = self.targets(env, room)

    def targets(self, env, room) -> frozenset:
        return frozenset({_before_door(env, room, inside=True)})


class LockedRoomOut(LockedRoom):
    """LockedRoom with the key in hand, in its room in front of the open door, facing it
    (where the leaving step ends; the other doors as there), up to standing in the
    hallway's middle column in that row, facing along the hallway as a right turn out of
    the door leaves the agent: from there the side predicates see both doors of every row
    passed.  (Of the two ways, this one keeps the synthesized LockedRoom within MiniGrid's
    190 steps on all of 5000 seeds, at most 189; the other needs up to 199.)"""

    SUBGOAL = AtTarget()

    def prepare(self, env) -> None:
        room, _ = _key_in_hand(env)
        env.agent_pos, env.agent_dir = _before_door(env, room, inside=True)
        mid = sum(_hallway(env)) // 2
        env.targets = frozenset({((mid, room.doorPos[1]), 1 if _is_west(env, room) else 3)})


class LockedRoomFind(LockedRoom):
    """LockedRoom with the key in hand, in the hallway's middle column in the row of the
    room it lay in, facing along the hallway (where the out step ends; the doors as
    there), up to facing the locked door from the hallway: the door search."""

    SUBGOAL = AtTarget()

    def prepare(self, env) -> None:
        room, _ = _key_in_hand(env)
        env.agent_pos = (sum(_hallway(env)) // 2, room.doorPos[1])
        env.agent_dir = 1 if env.np_random.random() < 0.5 else 3
        env.targets = _facing_locked_door(env)


class LockedRoomFaceDoor(LockedRoomLeave):
    """LockedRoom from where the leaving step starts (the key just picked up) up to
    facing the locked door from the hallway: the door-finding step."""

    def targets(self, env, room) -> frozenset:
        return _facing_locked_door(env)


class LockedRoomGoal(LockedRoom):
    """LockedRoom with the key in hand and the locked door just opened, the agent in front
    of it in the hallway, facing it (where the unlocking step ends; the other doors open
    or shut at random), up to reaching the goal: MiniGrid's own success."""

    def prepare(self, env) -> None:
        _key_in_hand(env)
        locked = _locked_room(env)
        door = env.grid.get(*locked.doorPos)
        door.is_locked, door.is_open = False, True
        env.agent_pos, env.agent_dir = _before_door(env, locked)


def _facing_locked_door(env) -> frozenset:
    """The hallway cell in front of LockedRoom's locked door, facing it."""
    return frozenset({_before_door(env, _locked_room(env))})


def _locked_room(env):
    room, = (r for r in env.rooms if r.locked)
    return room


def _is_west(env, room) -> bool:
    """Whether ``room`` lies west of LockedRoom's hallway."""
    return room.doorPos[0] < _hallway(env)[0]


def _before_door(env, room, inside: bool = False) -> tuple:
    """The cell in front of ``room``'s door and the direction that faces it: from the
    hallway, or from inside the room."""
    (x, y), step = room.doorPos, 1 if _is_west(env, room) != inside else -1
    return (x + step, y), 2 if step == 1 else 0


def _key_in_hand(env) -> tuple:
    """Put LockedRoom's key into the agent's hand, open its room's door and each other
    unlocked one at random: the key's room and the cell the key lay in."""
    rng = env.np_random
    grid = env.grid
    room = next(r for r in env.rooms if _room_holds(r, grid, "key"))
    for other in env.rooms:
        door = grid.get(*other.doorPos)
        if not door.is_locked:
            door.is_open = other is room or rng.random() < 0.5
    i, cell = _find_key(grid)
    _carry(env, i)
    return room, cell


def _find_key(grid) -> tuple:
    """The grid index of the (one) key and its cell."""
    i = next(i for i, obj in enumerate(grid.grid) if is_object(obj, "key"))
    return i, (i % grid.width, i // grid.width)


def _door_rows(env) -> list[int]:
    return sorted({room.doorPos[1] for room in env.rooms})


def _hallway(env) -> tuple[int, int]:
    """The hallway's west and east columns (the cells in front of the doors)."""
    xs = sorted({room.doorPos[0] for room in env.rooms})
    return xs[0] + 1, xs[-1] - 1


def _room_holds(room, grid, name: str) -> bool:
    (tx, ty), (w, h) = room.top, room.size
    return any(is_object(grid.get(x, y), name) for x in range(tx + 1, tx + w - 1) for y in range(ty + 1, ty + h - 1))


class UnlockPickupGetKey(UnlockPickup):
    """UnlockPickup up to picking up the key: DoorKey's key step in UnlockPickup's layout
    (the validation worlds of ``tasks/minigrid/doorkey-key.toml``)."""

    SUBGOAL = PickUp("key")


class UnlockPickupFaceDoor(UnlockPickup):
    """UnlockPickup with the key already in hand, up to facing the locked door: DoorKey's
    door step in UnlockPickup's layout (the validation worlds of
    ``tasks/minigrid/doorkey-door.toml``)."""

    SUBGOAL = Faces("lockedDoor")

    def prepare(self, env) -> None:
        _carry_key(env)


class UnlockPickupDrop(UnlockPickup):
    """UnlockPickup from where the door has just been unlocked (the key in hand, facing
    the open door from the cell before it, as ``toggle`` left the agent) up to facing
    the door again with the key put down: the curriculum's key-dropping step (the box
    can only be picked up with free hands)."""

    SUBGOAL = KeyDropped()

    def prepare(self, env) -> None:
        grid = env.grid
        for i, obj in enumerate(grid.grid):
            if obj is not None and obj.type == "key":
                _carry(env, i)
            elif obj is not None and obj.type == "door":
                obj.is_locked, obj.is_open = False, True
                env.door_pos = (i % grid.width, i // grid.width)
        x, y = env.door_pos
        env.agent_pos, env.agent_dir = (x - 1, y), 0  # facing the door (east)


class UnlockPickupEnter(UnlockPickupDrop):
    """UnlockPickup from the same start as the key-dropping step up to standing in the
    box's room with the key put down and the door shut (or with the box, where it
    stands right behind the door): the curriculum's room-entering step.  The box room
    is then a closed room like the one DoorKey's key was found in; left open, the key
    finder walks back out through the door."""

    SUBGOAL = ShutIn()
