"""The MiniGrid DSL (paper eq. 9): its signature, and what its predicates and skills mean.

Predicates look at the three cells around the agent: ``present(o)`` the cell
in front (where ``pickUp`` and ``toggle`` act), ``leftIs(o)`` / ``rightIs(o)``
along the agent's row to either side, as far as its view reaches;
``frontIsClear()`` etc. hold where ``move`` would enter the cell (empty, an open
door, the goal) and never for lava.  Objects: the goal, doors (``door`` any,
``closedDoor`` closed and unlocked, ``lockedDoor``), keys, boxes, balls, lava
and walls.  Every skill is one MiniGrid step.
"""

from __future__ import annotations

from typing import Callable

from pbrlang.domains.base import PredicateSig, Signature, SkillSig
from pbrlang.domains.minigrid.world import DONE, DROP, FORWARD, LEFT, PICKUP, RIGHT, STEPS, TOGGLE, TURN, MiniGridWorld

OBJECTS = ("goal", "door", "closedDoor", "lockedDoor", "key", "box", "ball", "lava", "wall")

MINIGRID_SIGNATURE = Signature(
    types=(("Object", OBJECTS),),
    predicates=(
        PredicateSig("present", ("Object",)),
        PredicateSig("leftIs", ("Object",)),
        PredicateSig("rightIs", ("Object",)),
        PredicateSig("frontIsClear"),
        PredicateSig("leftIsClear"),
        PredicateSig("rightIsClear"),
    ),
    skills=(
        SkillSig("move"),
        SkillSig("turnLeft"),
        SkillSig("turnRight"),
        SkillSig("pickUp", ("Object",)),
        SkillSig("put", ("Object",)),
        SkillSig("toggle"),
    ),
)


def is_object(obj, name: str) -> bool:
    """Whether a cell's content (a MiniGrid object, None, or ``"wall"`` off the grid)
    answers to the DSL object ``name``."""
    if obj is None:
        return False
    if obj == "wall":
        return name == "wall"
    t = obj.type
    if name == "door":
        return t == "door"
    if name == "closedDoor":
        return t == "door" and not obj.is_open and not obj.is_locked
    if name == "lockedDoor":
        return t == "door" and obj.is_locked
    return t == name


def names(obj) -> tuple[str, ...]:
    """The object names ``obj`` answers to (``is_object(obj, n)`` for exactly these ``n``)."""
    if obj is None:
        return ()
    if obj == "wall":
        return ("wall",)
    if obj.type == "door":
        if obj.is_locked:
            return ("door", "lockedDoor")
        return ("door",) if obj.is_open else ("door", "closedDoor")
    return (obj.type,)


def sees(cells: list, name: str) -> bool:
    for obj in cells:
        if is_object(obj, name):
            return True
    return False


def clear(obj) -> bool:
    """Whether ``move`` would enter a cell holding ``obj`` (never lava)."""
    if obj is None:
        return True
    if obj == "wall" or obj.type == "lava":
        return False
    return obj.can_overlap()


def predicate(name: str) -> Callable[..., bool]:
    if name == "present":
        return lambda w, o: is_object(w.cell("front"), o)
    if name == "leftIs":
        return lambda w, o: sees(w.ray("left"), o)
    if name == "rightIs":
        return lambda w, o: sees(w.ray("right"), o)
    if name == "frontIsClear":
        return lambda w: clear(w.cell("front"))
    if name == "leftIsClear":
        return lambda w: clear(w.cell("left"))
    if name == "rightIsClear":
        return lambda w: clear(w.cell("right"))
    raise KeyError(name)


def skill(name: str) -> Callable[..., float]:
    if name == "move":
        return lambda w: w.step(FORWARD)
    if name == "turnLeft":
        return lambda w: w.step(LEFT)
    if name == "turnRight":
        return lambda w: w.step(RIGHT)
    if name == "toggle":
        return lambda w: w.step(TOGGLE)
    if name == "pickUp":
        # picks up only the named object; otherwise the step passes doing nothing
        return lambda w, o: w.step(PICKUP if is_object(w.cell("front"), o) else DONE)
    if name == "put":
        return lambda w, o: w.step(DROP if is_object(w.env.carrying, o) else DONE)
    raise KeyError(name)


def abstraction(signature: Signature) -> Callable[[MiniGridWorld], int]:
    """α(σ) with the bits of :meth:`Domain.abstraction` over ``signature``'s ground
    predicates, from one look in each direction instead of one per ground predicate,
    memoized per pose on each grid content (``MiniGridWorld.sights``: the bit layout is
    the signature's, one for all MiniGrid tasks)."""
    present, left, right = {}, {}, {}
    clear_bits = [0, 0, 0]  # front, left, right
    for i, (name, args) in enumerate(signature.ground_predicates()):
        table = {"present": present, "leftIs": left, "rightIs": right}.get(name)
        if table is not None:
            table[args[0]] = 1 << i
        else:
            clear_bits[("frontIsClear", "leftIsClear", "rightIsClear").index(name)] = 1 << i
    front_clear, left_clear, right_clear = clear_bits
    sides = ((TURN["left"], left, left_clear), (TURN["right"], right, right_clear))

    def alpha(world: MiniGridWorld) -> int:
        env = world.env
        x, y = env.agent_pos
        d = env.agent_dir
        sights = world.sights  # on one grid, the bits depend on the pose alone
        bits = sights.get((x, y, d))
        if bits is None:
            bits = sights[(x, y, d)] = look(env, x, y, d)
        return bits

    def look(env, x, y, d) -> int:
        # MiniGridWorld.ray's looks, inlined
        grid = env.grid
        width, height, cells = grid.width, grid.height, grid.grid
        dx, dy = STEPS[d]
        cx, cy = x + dx, y + dy
        front = cells[cy * width + cx] if 0 <= cx < width and 0 <= cy < height else "wall"
        bits = front_clear if clear(front) else 0
        if front is not None:
            for o in names(front):
                bits |= present.get(o, 0)
        reach = env.agent_view_size // 2
        for turn, table, clear_bit in sides:
            dx, dy = STEPS[(d + turn) % 4]
            cx, cy = x + dx, y + dy
            for k in range(reach):
                if not (0 <= cx < width and 0 <= cy < height):
                    bits |= table.get("wall", 0)
                    break
                obj = cells[cy * width + cx]
                if obj is None:
                    if k == 0:
                        bits |= clear_bit
                else:
                    if k == 0 and clear(obj):
                        bits |= clear_bit
                    for o in names(obj):
                        bits |= table.get(o, 0)
                    if not obj.see_behind():
                        break
                cx, cy = cx + dx, cy + dy
        return bits

    return alpha
