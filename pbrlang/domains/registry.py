"""Built-in domain registrations.

Light on purpose: it imports no simulator.  Each id maps to a lazy
``"module:callable"`` entry point that :func:`pbrlang.domains.base.make` imports
only when the domain is made.
"""

from __future__ import annotations

from pbrlang.domains.base import register

_KAREL = "pbrlang.domains.karel.tasks"  # one module per task
_KAREL_GYM = "pbrlang.domains.karel.gym_env:KarelGymEnv"

register(
    "karel-stairclimber",
    f"{_KAREL}.stairclimber:StairClimber",
    gym_id="pbrlang/Karel-StairClimber-v0",
    gym_entry_point=_KAREL_GYM,
    summary="Karel: climb the diagonal stairs to the marker (LEAPS, 12x12)",
)
register(
    "karel-fourcorners",
    f"{_KAREL}.fourcorners:FourCorners",
    gym_id="pbrlang/Karel-FourCorners-v0",
    gym_entry_point=_KAREL_GYM,
    summary="Karel: put one marker in each corner of an empty box (LEAPS, 12x12)",
)
register(
    "karel-topoff",
    f"{_KAREL}.topoff:TopOff",
    gym_id="pbrlang/Karel-TopOff-v0",
    gym_entry_point=_KAREL_GYM,
    summary="Karel: add a marker on each bottom-row marker, end bottom-right (LEAPS, 12x12)",
)
register(
    "karel-maze",
    f"{_KAREL}.maze:Maze",
    gym_id="pbrlang/Karel-Maze-v0",
    gym_entry_point=_KAREL_GYM,
    summary="Karel: find the marker in a random DFS maze (LEAPS, 8x8)",
)
register(
    "karel-cleanhouse",
    f"{_KAREL}.cleanhouse:CleanHouse",
    gym_id="pbrlang/Karel-CleanHouse-v0",
    gym_entry_point=_KAREL_GYM,
    summary="Karel: pick up the 10 markers by the walls of a fixed house (LEAPS, 14x22)",
)
register(
    "karel-harvester",
    f"{_KAREL}.harvester:Harvester",
    gym_id="pbrlang/Karel-Harvester-v0",
    gym_entry_point=_KAREL_GYM,
    summary="Karel: pick up a marker from every cell (LEAPS, 8x8)",
)
register(
    "karel-doorkey",
    f"{_KAREL}.doorkey:DoorKey",
    gym_id="pbrlang/Karel-DoorKey-v0",
    gym_entry_point=_KAREL_GYM,
    summary="Karel: pick the key, pass the door, put it on the target (HPRL, 8x8)",
)

_MG = "pbrlang.domains.minigrid.tasks:"  # the paper's tasks
_MG_STEP = "pbrlang.domains.minigrid.handwritten:"  # the hand-written curriculum's steps
# The paper's MiniGrid tasks (Fig. 20) and FindObject; the validation worlds are other layouts
# that curriculum steps are checked in; every other id is a hand-written curriculum step.
_MG_TASKS = {
    "minigrid-findobject", "minigrid-crossing", "minigrid-lavacrossing",
    "minigrid-multiroom", "minigrid-lockedroom", "minigrid-doorkey", "minigrid-unlockpickup",
}
_MG_VALIDATION = {"minigrid-unlockpickup-key", "minigrid-unlockpickup-door"}
for _id, _entry, _summary in (
    ("minigrid-findobject", _MG + "FindObject", "MiniGrid: reach the goal in one room (curriculum step 1, 8x8)"),
    ("minigrid-crossing", _MG + "Crossing", "MiniGrid SimpleCrossing: reach the goal through a gap in a wall (9x9)"),
    ("minigrid-lavacrossing", _MG + "LavaCrossing", "MiniGrid LavaCrossing: reach the goal across a lava river (9x9)"),
    ("minigrid-multiroom-open", _MG + "OpenMultiRoom", "MiniGrid MultiRoom with open doors (curriculum step)"),
    ("minigrid-multiroom-door", _MG_STEP + "MultiRoomOpenDoor", "MiniGrid MultiRoom until a closed door is opened (curriculum step)"),
    ("minigrid-multiroom", _MG + "MultiRoom", "MiniGrid MultiRoom: open the doors through 2 rooms to the goal"),
    ("minigrid-lockedroom", _MG + "LockedRoom", "MiniGrid LockedRoom: fetch the key, unlock the goal's room (19x19)"),
    ("minigrid-doorkey", _MG + "DoorKey", "MiniGrid DoorKey: key, locked door, goal (8x8)"),
    ("minigrid-doorkey-key", _MG_STEP + "DoorKeyGetKey", "MiniGrid DoorKey until the key is picked up (curriculum step)"),
    ("minigrid-doorkey-door", _MG_STEP + "DoorKeyFaceDoor", "MiniGrid DoorKey, key in hand, until the agent faces the locked door (curriculum step)"),
    ("minigrid-doorkey-unlock", _MG_STEP + "DoorKeyUnlock", "MiniGrid DoorKey until the locked door is open (curriculum step)"),
    ("minigrid-lockedroom-key", _MG_STEP + "LockedRoomGetKey", "MiniGrid LockedRoom until the key is picked up (curriculum step)"),
    ("minigrid-lockedroom-look", _MG_STEP + "LockedRoomLook", "MiniGrid LockedRoom from in front of a room's door until the room is looked through: its key picked up, or at the far end of its middle row (curriculum step)"),
    ("minigrid-lockedroom-visit", _MG_STEP + "LockedRoomVisit", "MiniGrid LockedRoom from in front of a room's door until the room is looked through: its key picked up, or back facing the opposite door (curriculum step)"),
    ("minigrid-lockedroom-back", _MG_STEP + "LockedRoomBack", "MiniGrid LockedRoom from the far end of a looked-through room (or the locked door) until the agent faces the opposite door (curriculum step)"),
    ("minigrid-lockedroom-corner", _MG_STEP + "LockedRoomCorner", "MiniGrid LockedRoom until the agent stands in a hallway corner, facing round it to the left (curriculum step)"),
    ("minigrid-lockedroom-start", _MG_STEP + "LockedRoomStart", "MiniGrid LockedRoom until the agent faces the first row's west door or the last row's east door (curriculum step)"),
    ("minigrid-lockedroom-next", _MG_STEP + "LockedRoomNext", "MiniGrid LockedRoom from a visited row's door until the agent faces the next row's door on that side (curriculum step)"),
    ("minigrid-lockedroom-leave", _MG_STEP + "LockedRoomLeave", "MiniGrid LockedRoom, the key just picked up, until the agent faces its room's door from inside (curriculum step)"),
    ("minigrid-lockedroom-out", _MG_STEP + "LockedRoomOut", "MiniGrid LockedRoom, key in hand facing its room's door from inside, until the agent stands in the hallway's middle column (curriculum step)"),
    ("minigrid-lockedroom-find", _MG_STEP + "LockedRoomFind", "MiniGrid LockedRoom, key in hand in the hallway's middle column, until the agent faces the locked door (curriculum step)"),
    ("minigrid-lockedroom-goal", _MG_STEP + "LockedRoomGoal", "MiniGrid LockedRoom from in front of the locked door just opened, until the goal is reached (curriculum step)"),
    ("minigrid-lockedroom-door", _MG_STEP + "LockedRoomFaceDoor", "MiniGrid LockedRoom, the key just picked up, until the agent faces the locked door (curriculum step)"),
    ("minigrid-lockedroom-unlock", _MG_STEP + "LockedRoomUnlock", "MiniGrid LockedRoom until the locked door is open (curriculum step)"),
    ("minigrid-unlockpickup", _MG + "UnlockPickup", "MiniGrid UnlockPickup: unlock the door, pick up the box"),
    ("minigrid-unlockpickup-key", _MG_STEP + "UnlockPickupGetKey", "MiniGrid UnlockPickup until the key is picked up (DoorKey's key step in this layout)"),
    ("minigrid-unlockpickup-door", _MG_STEP + "UnlockPickupFaceDoor", "MiniGrid UnlockPickup, key in hand, until the agent faces the locked door (DoorKey's door step in this layout)"),
    ("minigrid-unlockpickup-drop", _MG_STEP + "UnlockPickupDrop", "MiniGrid UnlockPickup from the unlocked door, key in hand, until the key is put down, facing the door (curriculum step)"),
    ("minigrid-unlockpickup-enter", _MG_STEP + "UnlockPickupEnter", "MiniGrid UnlockPickup from the unlocked door, key in hand, until the agent is in the box room, key put down and door shut (curriculum step)"),
):
    _group = "task" if _id in _MG_TASKS else "validation" if _id in _MG_VALIDATION else "curriculum"
    register(_id, _entry, summary=_summary, group=_group)

# highway-env (the `highway` extra).  find_spec looks for the package without importing it.
import importlib.util as _util  # noqa: E402

_HW = "pbrlang.domains.highway.domain:"
_HW_MISSING = "" if _util.find_spec("highway_env") else " (not installed: pip install 'highway-env>=1.12,<1.13')"
register("highway", _HW + "highway",
         summary="highway-env: drive fast in the right-most lane without crashing (highway-v0, 4 lanes)" + _HW_MISSING)
register("highway-fast", _HW + "highway_fast",
         summary="highway-env: the same on highway-fast-v0's lighter traffic (3 lanes)" + _HW_MISSING)
