"""One MiniGrid episode: MiniGrid's own environment object, copied on write and memoized.

Every skill is one ``env.step`` of MiniGrid's dynamics.  Two things make the
synthesizer's many short runs from one start cheap, and neither changes what a
step does:

- copy on write: a copy shares the grid and its mutable objects (doors, keys,
  balls, boxes) with the world it came from until either takes a grid action
  (``pickUp``, ``put``, ``toggle``);
- per-pose memos: on one grid content, α(σ)'s bits and the effect of a turn or a
  move are functions of the agent's pose alone, so the copies of one start share
  them (``sights``, ``moves``) and a memoized turn or move replays its effect.

What a step is rewarded for is MiniGrid's own success (reaching the goal; in
UnlockPickup, picking up the box), or a curriculum step's subgoal (:mod:`.subgoal`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pbrlang.domains.minigrid.subgoal import Subgoal

# MiniGrid's action numbers (minigrid.core.actions.Actions); DONE does nothing but
# take a step: what pickUp(o) / put(o) do when o is not in front / not carried.
LEFT, RIGHT, FORWARD, PICKUP, DROP, TOGGLE, DONE = range(7)
STEPS = ((1, 0), (0, 1), (-1, 0), (0, -1))
"""The cell offset ahead for MiniGrid's ``agent_dir`` 0..3 (east, south, west, north)."""
TURN = {"front": 0, "right": 1, "left": 3}
"""Quarter turns from the agent's direction to the direction of a look."""

MUTABLE = frozenset({"door", "key", "ball", "box"})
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
                 "memos", "contents", "sights", "moves", "encodings")

    def __init__(self, env, subgoal: Subgoal | None = None):
        self.env = env
        self.done = False
        self.success = False
        self.raw_reward = 0.0
        self.subgoal = subgoal
        """None: MiniGrid's own task; otherwise a curriculum step's success."""
        self.end_test = subgoal.met if subgoal is not None and subgoal.held else None
        """A held subgoal's test (``Subgoal.met``, looked up once), or None."""
        self.movable = tuple(i for i, obj in enumerate(env.grid.grid) if obj is not None and obj.type in MUTABLE)
        """The grid cells that hold a mutable object, in order.  Only ``pickUp``, ``put``
        and ``toggle`` change them, and only in front of the agent (``step`` keeps this
        up to date), so a copy and the state key need not scan the whole grid."""
        self.held = ("carrying",) + tuple(
            name for name, value in vars(env).items()
            if name != "carrying" and getattr(value, "type", None) in MUTABLE)
        """The env's attributes that may hold a mutable object: the carried one, and
        task fields such as UnlockPickup's box."""
        self.shared = False
        """Whether the grid and its mutable objects may be another world's too (a copy
        shares them until a grid action, :meth:`_own`)."""
        self.memos: dict[tuple, tuple[dict, dict]] = {}
        """The grid contents this episode's worlds have met (``contents``), each with
        its memo of what is seen and where moves go (shared by the copies of one start)."""
        self.sights: dict = {}
        """alpha's bits per (x, y, direction) on the current grid (``MiniGridTask.abstraction``)."""
        self.moves: dict | None = {} if _plain_moves(env) else None
        """What MiniGrid's ``step`` did for (x, y, direction, action) on the current grid,
        for the turns and moves, whose effect is a function of these alone; None for an
        environment whose ``step`` does more."""
        self.encodings: dict[tuple, Any] = {}
        """MiniGrid's full-grid encoding (without the agent) per grid contents, for
        :meth:`observation` (shared by the copies of one start, like ``memos``)."""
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
        new.encodings = self.encodings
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
                cell = env.grid.get(*env.agent_pos)
                at_goal = terminated and cell is not None and cell.type == "goal"
                moves[key] = (env.agent_pos, env.agent_dir, terminated, at_goal)
            else:  # what MiniGridEnv.step does for this action here, replayed
                env.step_count += 1
                env.agent_pos, env.agent_dir, terminated, at_goal = known
                reward = env._reward() if at_goal else 0
            before = None
        else:
            if self.shared and action in _GRID_ACTIONS:
                self._own()
            goal = self.subgoal
            before = None if goal is None else goal.before(self, action)
            _, reward, terminated, truncated, _ = env.step(action)
            if action in _GRID_ACTIONS:
                self._track_front()
                self._enter_grid()
        test = self.end_test
        if test is not None:  # a held subgoal: the reward is whether the run's last state passes
            held = test(self, action, before)
            self.done = bool(terminated)
            if held == self.success:
                return 0.0
            self.success, self.raw_reward = held, env._reward() if held else 0.0
            return 1.0 if held else -1.0
        goal = self.subgoal
        gained = 0.0
        if goal is None:
            self.raw_reward += float(reward)
            if terminated and reward > 0 and not self.success:  # MiniGrid's own success
                self.success, gained = True, 1.0
        elif not self.success and goal.met(self, action, before):  # an event, rewarded as MiniGrid rewards a goal
            self.success, gained = True, 1.0
            self.raw_reward += float(env._reward())
        # MiniGrid's truncation at max_steps is the domain's horizon: the interpreter
        # ends the run there as a budget stop, so only termination sets done.
        self.done = bool(terminated)
        return gained

    def _track_front(self) -> None:
        """Keep ``movable`` right after an action that may have changed the cell in front."""
        env = self.env
        x, y = env.agent_pos
        dx, dy = STEPS[env.agent_dir]
        i = (y + dy) * env.grid.width + x + dx
        obj = env.grid.grid[i]
        if (obj is not None and obj.type in MUTABLE) != (i in self.movable):
            self.movable = tuple(sorted(set(self.movable) ^ {i}))

    def cell(self, offset: str):
        """The object in front of (``front``), left of or right of the agent, or None."""
        return self.ray(offset, 1)[0]

    def ray(self, offset: str, reach: int = 0) -> list:
        """The cells the agent sees in a straight line ``front``, ``left`` or ``right``
        within ``reach`` cells (default: its view, ``agent_view_size // 2``), nearest
        first, up to and including the first one that blocks sight (a wall, a closed door).
        Outside the grid is ``"wall"``."""
        env = self.env
        x, y = env.agent_pos
        dx, dy = STEPS[(env.agent_dir + TURN[offset]) % 4]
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

    def observation(self) -> Any:
        """The full grid as MiniGrid encodes it (``W x H x 3`` uint8: object, colour,
        state per cell) with the agent drawn in as (agent, red, direction), the input a
        fully observing MiniGrid agent gets.  The grid part is encoded once per contents."""
        from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX

        env = self.env
        grid = self.encodings.get(self.contents)
        if grid is None:
            grid = self.encodings[self.contents] = env.grid.encode()
        out = grid.copy()
        x, y = env.agent_pos
        out[x, y] = (OBJECT_TO_IDX["agent"], COLOR_TO_IDX["red"], env.agent_dir)
        return out

    def snapshot(self) -> tuple:
        """Everything the future depends on: the cycle key (pose, carried object, grid,
        episode flags) and MiniGrid's step counter."""
        return state(self) + (self.env.step_count,)


def _plain_moves(env) -> bool:
    """Whether ``env.step`` is MiniGridEnv's for turns and moves (UnlockPickup's adds to
    pick-ups only), so that their effect can be memoized (``MiniGridWorld.moves``)."""
    from minigrid.envs.unlockpickup import UnlockPickupEnv
    from minigrid.minigrid_env import MiniGridEnv

    owner = next(c for c in type(env).__mro__ if "step" in vars(c))
    return owner in (MiniGridEnv, UnlockPickupEnv) and env.render_mode is None and "step" not in vars(env)


def probe(world: MiniGridWorld) -> tuple:
    """The cheap half of the cycle key: the agent's pose."""
    env = world.env
    return (tuple(env.agent_pos), env.agent_dir)


def state(world: MiniGridWorld) -> tuple:
    """The snapshot without MiniGrid's step counter.  The counter only discounts the raw
    reward of a later success, and a loop that comes back to a state with no reward in
    between repeats to the horizon without one: so cycle detection may ignore it (with
    it, no MiniGrid loop would ever be seen to cycle).  Of the grid it keeps the cells
    that can change (``MiniGridWorld.contents``): the rest is the seed's and fixed.  A
    room-visiting step's ``looked`` flag (set by its subgoal) is part of the state too."""
    env = world.env
    carrying = env.carrying
    return (
        tuple(env.agent_pos), env.agent_dir,
        None if carrying is None else (carrying.type, carrying.color),
        world.contents, world.done, world.success, getattr(env, "looked", False),
    )
