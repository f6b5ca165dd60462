"""MiniGrid tasks (paper §5.2, eq. 9, Fig. 20) on the Farama ``minigrid`` package.

The world is MiniGrid's own environment object; every skill is one
``env.step`` of MiniGrid's dynamics, and predicates read its grid, so programs
run against the real simulator.  (A turn or move that MiniGrid already made from
the same pose on the same grid replays the effect it recorded then, and α(σ)'s
bits are memoized alike: ``MiniGridWorld.moves`` and ``sights``.)

Predicates look at the three cells around the agent: ``present(o)`` the cell
in front (where ``pickUp`` and ``toggle`` act), ``leftIs(o)`` / ``rightIs(o)``
the cells beside it; ``frontIsClear()`` etc. hold where ``move`` would enter
the cell (empty, an open door, the goal) and never for lava.  Objects: the goal,
doors (``door`` any, ``closedDoor`` closed and unlocked, ``lockedDoor``), keys,
boxes, balls, lava and walls.

Reward: a skill call returns 1.0 when it completes the task (reaching the goal;
in UnlockPickup, picking up the box), as the paper counts success; MiniGrid's
own time-discounted reward is kept as ``world.raw_reward``.
"""

from __future__ import annotations

from typing import Any, Callable

from pbrlang.domains.base import BadEnvArg, Domain, PredicateSig, Signature, SkillSig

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

# MiniGrid's action numbers (minigrid.core.actions.Actions); DONE does nothing but
# take a step: what pickUp(o) / put(o) do when o is not in front / not carried.
LEFT, RIGHT, FORWARD, PICKUP, DROP, TOGGLE, DONE = range(7)
_STEPS = ((1, 0), (0, 1), (-1, 0), (0, -1))  # MiniGrid's agent_dir 0..3 (east, south, west, north)
_TURN = {"front": 0, "right": 1, "left": 3}


_DOOR_SUBGOALS = {"open": "closedDoor", "unlock": "lockedDoor"}
"""Subgoals met by toggling such a door open."""
_FACE_SUBGOALS = {"door": "lockedDoor"}
"""Subgoals met by an action that leaves the agent facing such an object."""
_MUTABLE = frozenset({"door", "key", "ball", "box"})
"""Object types that ``step`` mutates (a door's state, a carried object's position)."""
_GRID_ACTIONS = frozenset({PICKUP, DROP, TOGGLE})
"""The actions that may change the grid (the cell in front: a pick-up, a drop, a box
toggled open)."""


def _shallow(obj):
    """``copy.copy`` for MiniGrid's plain objects (envs, grids, world objects), without
    its ``__reduce_ex__`` round trip: a third of the time of copying a world."""
    new = object.__new__(obj.__class__)
    new.__dict__ = obj.__dict__.copy()
    return new


def _copy_object(obj, copies: dict):
    """A copy of a mutable object, one per original (``copies`` maps ids)."""
    new = copies.get(id(obj))
    if new is None:
        new = copies[id(obj)] = _shallow(obj)
        if getattr(obj, "contains", None) is not None:
            new.contains = _copy_object(obj.contains, copies)
    return new


class MiniGridWorld:
    """One episode: MiniGrid's environment plus the episode's bookkeeping."""

    __slots__ = ("env", "done", "success", "raw_reward", "subgoal", "end_test", "movable", "held", "shared",
                 "memos", "contents", "sights", "moves")

    def __init__(self, env, subgoal: str | None = None):
        self.env = env
        self.done = False
        self.success = False
        self.raw_reward = 0.0
        self.subgoal = subgoal
        """None: MiniGrid's own task; ``"key"``: done on picking up a key; ``"open"``:
        done on opening a closed door; ``"unlock"``: done on opening a locked door;
        ``"door"``: done on facing the locked door; ``"drop"``: done on facing
        UnlockPickup's open door with free hands; ``"inside"``: done once the agent
        stands past that door, the door shut and its hands free, or has picked up the
        box; ``"visit"`` and ``"at"``: LockedRoom's sweep steps, done where the run
        ends (``_HELD_SUBGOALS``) (the curriculum's intermediate tasks)."""
        self.end_test = _HELD_SUBGOALS.get(subgoal)
        """The test of a subgoal met where the run ends, or None."""
        self.movable = tuple(i for i, obj in enumerate(env.grid.grid) if obj is not None and obj.type in _MUTABLE)
        """The grid cells that hold a mutable object, in order.  Only ``pickUp``, ``put``
        and ``toggle`` change them, and only in front of the agent (``step`` keeps this
        up to date), so a copy and the state key need not scan the whole grid."""
        self.held = ("carrying",) + tuple(
            name for name, value in vars(env).items()
            if name != "carrying" and getattr(value, "type", None) in _MUTABLE)
        """The env's attributes that may hold a mutable object: the carried one, and
        task fields such as UnlockPickup's box."""
        self.shared = False
        """Whether the grid and its mutable objects may be another world's too (a copy
        shares them until a grid action, :meth:`_own`)."""
        self.memos: dict[tuple, tuple[dict, dict]] = {}
        """The grid contents this episode's worlds have met (``contents``), each with
        its memo of what is seen and where moves go (shared by the copies of one start)."""
        self.sights: dict = {}
        """alpha's bits per (x, y, direction) on the current grid (``abstraction``)."""
        self.moves: dict | None = {} if _plain_moves(env) else None
        """What MiniGrid's ``step`` did for (x, y, direction, action) on the current grid,
        for the turns and moves, whose effect is a function of these alone; None for an
        environment whose ``step`` does more."""
        self._enter_grid()

    def copy(self) -> "MiniGridWorld":
        """An independent episode state.  The environment's own fields are copied; the
        grid and the objects that doors, pick-ups and drops mutate (doors, keys, balls,
        boxes) are shared until either world takes a grid action (copy on write,
        :meth:`_own`).  Walls, goals, lava, the spaces and the RNG (which ``step`` never
        uses) are always shared."""
        new = object.__new__(MiniGridWorld)
        new.env, new.subgoal, new.end_test = _shallow(self.env), self.subgoal, self.end_test
        new.movable, new.held = self.movable, self.held
        new.done, new.success, new.raw_reward = self.done, self.success, self.raw_reward
        new.memos, new.contents, new.sights, new.moves = self.memos, self.contents, self.sights, self.moves
        new.shared = self.shared = True
        return new

    def _own(self) -> None:
        """Take private copies of the grid's cell list and its mutable objects (and those
        the env holds), before a grid action changes them."""
        env = self.env
        copies: dict[int, Any] = {}
        cells = env.grid.grid[:]
        for i in self.movable:
            cells[i] = _copy_object(cells[i], copies)
        grid = _shallow(env.grid)
        grid.grid = cells
        env.grid = grid
        for name in self.held:
            value = getattr(env, name)
            if value is not None:
                setattr(env, name, _copy_object(value, copies))
        self.shared = False

    def _enter_grid(self) -> None:
        """Key the grid's current contents (``contents``: its mutable cells' encodings)
        and switch to their memo (at the start, and after each grid action)."""
        cells = self.env.grid.grid
        self.contents = key = tuple((i, cells[i].encode()) for i in self.movable)
        memo = self.memos.get(key)
        if memo is None:
            memo = self.memos[key] = ({}, {} if self.moves is not None else None)
        self.sights, self.moves = memo

    def step(self, action: int) -> float:
        env = self.env
        moves = self.moves
        if action <= FORWARD and moves is not None:  # LEFT, RIGHT, FORWARD
            key = (*env.agent_pos, env.agent_dir, action)
            known = moves.get(key)
            if known is None:
                _, reward, terminated, _, _ = env.step(action)
                env.agent_pos = tuple(env.agent_pos)
                goal = terminated and _is(env.grid.get(*env.agent_pos), "goal")
                moves[key] = (env.agent_pos, env.agent_dir, terminated, goal)
            else:  # what MiniGridEnv.step does for this action here, replayed
                env.step_count += 1
                env.agent_pos, env.agent_dir, terminated, goal = known
                reward = env._reward() if goal else 0
            shut = None
        else:
            if self.shared and action in _GRID_ACTIONS:
                self._own()
            shut = None  # the door a toggle may open, for the "open" / "unlock" subgoals
            if action == TOGGLE and self.subgoal in _DOOR_SUBGOALS:
                front = self.cell("front")
                shut = front if _is(front, _DOOR_SUBGOALS[self.subgoal]) else None
            _, reward, terminated, truncated, _ = env.step(action)
            if action in _GRID_ACTIONS:
                self._track_front()
                self._enter_grid()
        test = self.end_test
        if test is not None:
            held = test(env)
            self.done = bool(terminated)
            if held == self.success:
                return 0.0
            self.success, self.raw_reward = held, env._reward() if held else 0.0
            return 1.0 if held else -1.0
        if self.subgoal is None:
            event = terminated and reward > 0  # MiniGrid's own success
        else:
            # An intermediate task's event is rewarded as MiniGrid rewards a goal, but the
            # episode goes on: the program must end by itself (the non-termination penalty
            # sees to it), as a procedure that a later task calls must return.
            event = (shut is not None and shut.is_open) or (
                self.subgoal == "key" and action == PICKUP and _is(env.carrying, "key")) or (
                self.subgoal in _FACE_SUBGOALS and _is(self.cell("front"), _FACE_SUBGOALS[self.subgoal])) or (
                self.subgoal in _STATE_SUBGOALS and _STATE_SUBGOALS[self.subgoal](env))
            reward = env._reward() if event and not self.success else 0.0
        self.raw_reward += float(reward)
        gained = 0.0
        if event and not self.success:
            self.success, gained = True, 1.0
        # MiniGrid's truncation at max_steps is the domain's horizon: the interpreter
        # ends the run there as a budget stop, so only termination sets done.
        self.done = bool(terminated)
        return gained

    def _track_front(self) -> None:
        """Keep ``movable`` right after an action that may have changed the cell in front."""
        env = self.env
        x, y = env.agent_pos
        dx, dy = _STEPS[env.agent_dir]
        i = (y + dy) * env.grid.width + x + dx
        obj = env.grid.grid[i]
        if (obj is not None and obj.type in _MUTABLE) != (i in self.movable):
            self.movable = tuple(sorted(set(self.movable) ^ {i}))

    def cell(self, offset: str):
        """The object in front of (``front``), left of or right of the agent, or None."""
        return self.ray(offset, 1)[0]

    def ray(self, offset: str, reach: int = 0) -> list:
        """The cells the agent sees in a straight line ``front``, ``left`` or ``right``
        within ``reach`` cells (default: its view, ``agent_view_size // 2``), nearest
        first, up to and including the first one that blocks sight (a wall, a closed door)."""
        env = self.env
        x, y = env.agent_pos
        dx, dy = _STEPS[(env.agent_dir + _TURN[offset]) % 4]
        grid = env.grid
        width, height, cells = grid.width, grid.height, grid.grid
        seen = []
        for k in range(1, (reach or env.agent_view_size // 2) + 1):
            cx, cy = x + k * dx, y + k * dy
            if not (0 <= cx < width and 0 <= cy < height):
                seen.append("wall")
                break
            obj = cells[cy * width + cx]
            seen.append(obj)
            if obj is not None and not obj.see_behind():
                break
        return seen

    def snapshot(self) -> tuple:
        """Everything the future depends on: the cycle key (pose, carried object, grid,
        episode flags) and MiniGrid's step counter."""
        return _state(self) + (self.env.step_count,)


def _is(obj, name: str) -> bool:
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


def _names(obj) -> tuple[str, ...]:
    """The object names ``obj`` answers to (``_is(obj, n)`` for exactly these ``n``)."""
    if obj is None:
        return ()
    if obj == "wall":
        return ("wall",)
    if obj.type == "door":
        if obj.is_locked:
            return ("door", "lockedDoor")
        return ("door",) if obj.is_open else ("door", "closedDoor")
    return (obj.type,)


def _sees(cells: list, name: str) -> bool:
    for obj in cells:
        if _is(obj, name):
            return True
    return False


def _clear(obj) -> bool:
    if obj is None:
        return True
    if obj == "wall" or obj.type == "lava":
        return False
    return obj.can_overlap()


def _dropped(env) -> bool:
    """Hands free and facing UnlockPickup's open door (at ``env.door_pos``) from before it."""
    x, y = env.door_pos
    return (env.carrying is None and tuple(env.agent_pos) == (x - 1, y) and env.agent_dir == 0
            and env.grid.get(x, y).is_open)


def _shut_in(env) -> bool:
    """The box picked up (it can stand right behind the door), or: the agent past the
    door at ``env.door_pos`` (east of it), the door shut, the hands free and the box
    still there (``toggle`` on a box destroys it): UnlockPickup's box room, closed like
    DoorKey's key room."""
    box = env.obj
    if env.carrying is box:
        return True
    x, y = env.door_pos
    return (env.carrying is None and env.agent_pos[0] > x and not env.grid.get(x, y).is_open
            and env.grid.get(*box.cur_pos) is box)


def _visited(env) -> bool:
    """The key picked up and the agent still facing the cell it lay in (``env.key_cell``:
    a look that walks on after the pick-up can end where a look through an empty room
    ends, and the caller could not tell them apart); or, when the room behind the faced
    door has no key (``env.key_behind``), the agent at one of ``env.targets`` after it
    has stood at the room's far end (``env.far``; ``env.looked`` remembers it)."""
    if tuple(env.agent_pos) == env.far:
        env.looked = True
    if _is(env.carrying, "key"):
        (x, y), (dx, dy) = env.agent_pos, _STEPS[env.agent_dir]
        return (x + dx, y + dy) == env.key_cell
    return not env.key_behind and env.looked and _at_target(env)


def _at_target(env) -> bool:
    """The agent at one of ``env.targets``: (cell, direction) pairs."""
    return (tuple(env.agent_pos), env.agent_dir) in env.targets


_STATE_SUBGOALS = {"drop": _dropped, "inside": _shut_in}
"""Subgoals met once the environment passes a test (checked after every action)."""
_HELD_SUBGOALS = {"visit": _visited, "at": _at_target}
"""Subgoals met where the run ends: 1.0 is gained when the test starts to hold and given
back when it stops, so a run's reward is whether its last state passes.  For steps whose
procedure a later one continues from (the room sweep's): ending anywhere else after
passing through the state would leave the caller lost."""


def _carry(env, i: int) -> None:
    """Put the object in grid cell ``i`` into the agent's hand (a step's prepared start)."""
    obj = env.grid.grid[i]
    env.grid.grid[i], env.carrying = None, obj
    obj.cur_pos = (-1, -1)  # as MiniGrid marks a carried object


def _plain_moves(env) -> bool:
    """Whether ``env.step`` is MiniGridEnv's for turns and moves (UnlockPickup's adds to
    pick-ups only), so that their effect can be memoized (``MiniGridWorld.moves``)."""
    from minigrid.envs.unlockpickup import UnlockPickupEnv
    from minigrid.minigrid_env import MiniGridEnv

    owner = next(c for c in type(env).__mro__ if "step" in vars(c))
    return owner in (MiniGridEnv, UnlockPickupEnv) and env.render_mode is None and "step" not in vars(env)


def _no_observation():
    return None


def _probe(world: MiniGridWorld) -> tuple:
    env = world.env
    return (tuple(env.agent_pos), env.agent_dir)


def _state(world: MiniGridWorld) -> tuple:
    """The snapshot without MiniGrid's step counter.  The counter only discounts the raw
    reward of a later success, and a loop that comes back to a state with no reward in
    between repeats to the horizon without one: so cycle detection may ignore it (with
    it, no MiniGrid loop would ever be seen to cycle).  Of the grid it keeps the cells
    that can change (``MiniGridWorld.contents``): the rest is the seed's and fixed.  The
    room-visiting step's ``looked`` flag is part of the state too."""
    env = world.env
    carrying = env.carrying
    return (
        tuple(env.agent_pos), env.agent_dir,
        None if carrying is None else (carrying.type, carrying.color),
        world.contents, world.done, world.success, getattr(env, "looked", False),
    )


class MiniGridTask(Domain):
    """A MiniGrid task: an environment class and its settings."""

    signature = MINIGRID_SIGNATURE
    ARGS: tuple[str, ...] = ()
    """Env args this task takes (besides ``max_steps``, MiniGrid's episode length)."""
    CACHE = 512
    """Initial states kept (seed -> state); a reset copies one."""
    SUBGOAL: str | None = None
    """An intermediate task's success event (see ``MiniGridWorld.subgoal``)."""

    def __init__(self, **env_args: Any):
        unknown = sorted(set(env_args) - set(self.ARGS) - {"max_steps"})
        if unknown:
            raise BadEnvArg(f"unknown env arg {unknown[0]!r}; {self.id or type(self).__name__} takes: "
                            f"{', '.join(sorted(set(self.ARGS) | {'max_steps'}))}")
        for k, v in env_args.items():
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise BadEnvArg(f"env arg {k}={v!r} must be a positive integer")
        self.settings = env_args
        self.horizon = self.make_env(**env_args).max_steps
        self._starts: dict[int, MiniGridWorld] = {}

    def make_env(self, **env_args):
        raise NotImplementedError

    def prepare(self, env) -> None:
        """Change a freshly reset environment into the task's initial state (a
        curriculum step's simplified world); MiniGrid's own tasks keep it as it is."""

    # -- Domain interface -----------------------------------------------------------
    def reset(self, seed: int) -> MiniGridWorld:
        """A fresh episode for ``seed``: an independent copy of the seed's initial state."""
        start = self._starts.get(seed)
        if start is None:
            env = self.make_env(**self.settings)
            env.reset(seed=seed)
            env.gen_obs = _no_observation  # programs read the grid, not the agent's view
            self.prepare(env)
            if len(self._starts) >= self.CACHE:
                self._starts.pop(next(iter(self._starts)))
            start = self._starts[seed] = MiniGridWorld(env, self.SUBGOAL)
        return start.copy()

    def predicate(self, name: str) -> Callable[..., bool]:
        if name == "present":
            return lambda w, o: _is(w.cell("front"), o)
        if name == "leftIs":
            return lambda w, o: _sees(w.ray("left"), o)
        if name == "rightIs":
            return lambda w, o: _sees(w.ray("right"), o)
        if name == "frontIsClear":
            return lambda w: _clear(w.cell("front"))
        if name == "leftIsClear":
            return lambda w: _clear(w.cell("left"))
        if name == "rightIsClear":
            return lambda w: _clear(w.cell("right"))
        raise KeyError(name)

    def abstraction(self) -> Callable[[MiniGridWorld], int]:
        """The same bits as :meth:`Domain.abstraction`, from one look in each direction
        instead of one per ground predicate, memoized per pose on each grid content
        (``MiniGridWorld.sights``: the bit layout is the signature's, one for all
        MiniGrid tasks)."""
        present, left, right = {}, {}, {}
        clear = [0, 0, 0]  # front, left, right
        for i, (name, args) in enumerate(self.signature.ground_predicates()):
            table = {"present": present, "leftIs": left, "rightIs": right}.get(name)
            if table is not None:
                table[args[0]] = 1 << i
            else:
                clear[("frontIsClear", "leftIsClear", "rightIsClear").index(name)] = 1 << i
        front_clear, left_clear, right_clear = clear
        sides = ((_TURN["left"], left, left_clear), (_TURN["right"], right, right_clear))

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
            # world.ray's looks, inlined
            grid = env.grid
            width, height, cells = grid.width, grid.height, grid.grid
            dx, dy = _STEPS[d]
            cx, cy = x + dx, y + dy
            front = cells[cy * width + cx] if 0 <= cx < width and 0 <= cy < height else "wall"
            bits = front_clear if _clear(front) else 0
            if front is not None:
                for o in _names(front):
                    bits |= present.get(o, 0)
            reach = env.agent_view_size // 2
            for turn, table, clear_bit in sides:
                dx, dy = _STEPS[(d + turn) % 4]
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
                        if k == 0 and _clear(obj):
                            bits |= clear_bit
                        for o in _names(obj):
                            bits |= table.get(o, 0)
                        if not obj.see_behind():
                            break
                    cx, cy = cx + dx, cy + dy
            return bits

        return alpha

    def skill(self, name: str) -> Callable[..., float]:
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
            return lambda w, o: w.step(PICKUP if _is(w.cell("front"), o) else DONE)
        if name == "put":
            return lambda w, o: w.step(DROP if _is(w.env.carrying, o) else DONE)
        raise KeyError(name)

    def cycle_keys(self):
        return _probe, _state

    def episode_extras(self, world: MiniGridWorld) -> dict[str, float]:
        return {"raw_reward": world.raw_reward}

    def is_success(self, world: MiniGridWorld, total_reward: float) -> bool:
        return world.success

    def render_text(self, world: MiniGridWorld) -> str:
        return world.env.pprint_grid()

    def render_rgb(self, world: MiniGridWorld):
        return world.env.get_frame(highlight=False)


# ----- the tasks ---------------------------------------------------------------------------


class Crossing(MiniGridTask):
    """SimpleCrossing: reach the goal across walls with one gap each (MiniGrid-SimpleCrossingS9N1)."""

    ARGS = ("size", "num_crossings")

    def make_env(self, size=9, num_crossings=1, max_steps=None):
        from minigrid.core.world_object import Wall
        from minigrid.envs.crossing import CrossingEnv

        return CrossingEnv(size=size, num_crossings=num_crossings, obstacle_type=Wall, max_steps=max_steps)


class LavaCrossing(MiniGridTask):
    """LavaCrossing: reach the goal across lava rivers; lava ends the episode (MiniGrid-LavaCrossingS9N1)."""

    ARGS = ("size", "num_crossings")

    def make_env(self, size=9, num_crossings=1, max_steps=None):
        from minigrid.core.world_object import Lava
        from minigrid.envs.crossing import CrossingEnv

        return CrossingEnv(size=size, num_crossings=num_crossings, obstacle_type=Lava, max_steps=max_steps)


class MultiRoom(MiniGridTask):
    """MultiRoom: rooms in a chain joined by closed doors; the goal is in the last (MiniGrid-MultiRoom-N2-S4)."""

    ARGS = ("num_rooms", "max_room_size")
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


class MultiRoomOpenDoor(MultiRoom):
    """MultiRoom up to opening a closed door: the curriculum's door-opening step."""

    SUBGOAL = "open"


class OpenMultiRoom(MultiRoom):
    """MultiRoom with every door open: the curriculum's door-less step (paper §5.2)."""

    OPEN_DOORS = True


class LockedRoom(MiniGridTask):
    """LockedRoom: fetch the key from one room to unlock the room with the goal (MiniGrid-LockedRoom)."""

    ARGS = ("size",)

    def make_env(self, size=19, max_steps=None):
        from minigrid.envs.lockedroom import LockedRoomEnv

        if size % 6 != 1 or size < 13:
            # MiniGrid sizes the east rooms like the west ones and every row of rooms
            # size // 3 + 1 high: unless size is odd and one more than a multiple of 3, the
            # last rooms overlap the outer wall, and a key or goal placed there is off the map
            raise BadEnvArg(f"env arg size={size}: LockedRoom's layout needs size = 6k + 1 "
                            "of at least 13 (13, 19, 25, 31, ...)")

        return LockedRoomEnv(size=size, max_steps=max_steps)


class DoorKey(MiniGridTask):
    """DoorKey: pick up the key, unlock the door, reach the goal (MiniGrid-DoorKey-8x8)."""

    ARGS = ("size",)

    def make_env(self, size=8, max_steps=None):
        from minigrid.envs.doorkey import DoorKeyEnv

        return DoorKeyEnv(size=size, max_steps=max_steps)


class DoorKeyGetKey(DoorKey):
    """DoorKey up to picking up the key: the curriculum's key-fetching step."""

    SUBGOAL = "key"


class DoorKeyFaceDoor(DoorKey):
    """DoorKey with the key already in hand, up to facing the locked door: the
    door-finding step.  (On the floor, the key lies in the one cell the door can be
    faced from in 8% of the worlds, and in the way along the walls in more.)"""

    SUBGOAL = "door"

    def prepare(self, env) -> None:
        _carry_key(env)


def _carry_key(env) -> None:
    """Put the (one) key on the grid into the agent's hand."""
    for i, obj in enumerate(env.grid.grid):
        if obj is not None and obj.type == "key":
            _carry(env, i)


class DoorKeyUnlock(DoorKey):
    """DoorKey up to opening the locked door: the curriculum's door-unlocking step."""

    SUBGOAL = "unlock"


class LockedRoomGetKey(LockedRoom):
    """LockedRoom up to picking up the key (it lies in one of the unlocked rooms)."""

    SUBGOAL = "key"


class LockedRoomUnlock(LockedRoom):
    """LockedRoom up to opening the locked room's door."""

    SUBGOAL = "unlock"


class LockedRoomLook(LockedRoom):
    """LockedRoom from the hallway cell in front of an unlocked room's door, open, facing
    it, up to having looked through that room: the key picked up if it is there,
    otherwise standing at the far end of the room's middle row (the side predicates see
    the whole room only from there).  The faced door is the key room's in half of the
    worlds."""

    SUBGOAL = "visit"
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

    SUBGOAL = "at"

    def prepare(self, env) -> None:
        rows = _door_rows(env)
        west, east = _hallway(env)
        top, bottom = rows[0] - 2, rows[-1] + 2
        env.targets = frozenset({((west, top), 2), ((west, bottom), 1), ((east, bottom), 0), ((east, top), 3)})


class LockedRoomStart(LockedRoom):
    """LockedRoom from MiniGrid's start up to facing, from the hallway, the west door of
    the first row of rooms or the east door of the last (the curriculum's sweep start:
    from there the row-advancing step, always to the left, meets every row)."""

    SUBGOAL = "at"

    def prepare(self, env) -> None:
        rows = _door_rows(env)
        west, east = _hallway(env)
        env.targets = frozenset({((west, rows[0]), 2), ((east, rows[-1]), 0)})


class LockedRoomNext(LockedRoom):
    """LockedRoom from the hallway cell in front of a west door (an east one), facing it,
    with the rooms of its row and the rows above (below) visited and their doors open, up
    to facing the door on the same side of the next row down (up): the curriculum's
    row-advancing step."""

    SUBGOAL = "at"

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

    SUBGOAL = "at"

    def prepare(self, env) -> None:
        room, (kx, ky) = _key_in_hand(env)
        row = room.doorPos[1]
        hallward = 0 if _is_west(env, room) else 2
        if ky == row:
            (dx, dy), d = _STEPS[hallward], (hallward + 2) % 4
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

    SUBGOAL = "at"

    def prepare(self, env) -> None:
        room, _ = _key_in_hand(env)
        env.agent_pos, env.agent_dir = _before_door(env, room, inside=True)
        mid = sum(_hallway(env)) // 2
        env.targets = frozenset({((mid, room.doorPos[1]), 1 if _is_west(env, room) else 3)})


class LockedRoomFind(LockedRoom):
    """LockedRoom with the key in hand, in the hallway's middle column in the row of the
    room it lay in, facing along the hallway (where the out step ends; the doors as
    there), up to facing the locked door from the hallway: the door search."""

    SUBGOAL = "at"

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
    i = next(i for i, obj in enumerate(grid.grid) if _is(obj, "key"))
    return i, (i % grid.width, i // grid.width)


def _door_rows(env) -> list[int]:
    return sorted({room.doorPos[1] for room in env.rooms})


def _hallway(env) -> tuple[int, int]:
    """The hallway's west and east columns (the cells in front of the doors)."""
    xs = sorted({room.doorPos[0] for room in env.rooms})
    return xs[0] + 1, xs[-1] - 1


def _room_holds(room, grid, name: str) -> bool:
    (tx, ty), (w, h) = room.top, room.size
    return any(_is(grid.get(x, y), name) for x in range(tx + 1, tx + w - 1) for y in range(ty + 1, ty + h - 1))


class UnlockPickup(MiniGridTask):
    """UnlockPickup: unlock the door and pick up the box behind it (MiniGrid-UnlockPickup)."""

    ARGS = ("room_size",)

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


class UnlockPickupGetKey(UnlockPickup):
    """UnlockPickup up to picking up the key: DoorKey's key step in UnlockPickup's layout
    (the validation worlds of ``tasks/minigrid/doorkey-key.toml``)."""

    SUBGOAL = "key"


class UnlockPickupFaceDoor(UnlockPickup):
    """UnlockPickup with the key already in hand, up to facing the locked door: DoorKey's
    door step in UnlockPickup's layout (the validation worlds of
    ``tasks/minigrid/doorkey-door.toml``)."""

    SUBGOAL = "door"

    def prepare(self, env) -> None:
        _carry_key(env)


class UnlockPickupDrop(UnlockPickup):
    """UnlockPickup from where the door has just been unlocked (the key in hand, facing
    the open door from the cell before it, as ``toggle`` left the agent) up to facing
    the door again with the key put down: the curriculum's key-dropping step (the box
    can only be picked up with free hands)."""

    SUBGOAL = "drop"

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

    SUBGOAL = "inside"


class FindObject(MiniGridTask):
    """FindObject: one walled room, agent and goal at random cells (the paper's first curriculum task)."""

    ARGS = ("size",)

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
