"""Subgoals: what a curriculum step is rewarded for, in place of MiniGrid's own success.

A step's worlds are its task's; only the success event differs (picking up the
key, opening a door, standing at a place).  Two kinds, by how they are rewarded:

- :class:`Event`: 1.0 the first time the event happens, MiniGrid's time-discounted
  reward kept as ``raw_reward``, as for reaching a goal;
- :class:`Held`: 1.0 while the last state passes the test, given back when it stops,
  so a run's reward is whether it ends there.  For steps whose procedure a later one
  continues from: ending anywhere else after passing through the state would leave
  the caller lost.

Neither ends the episode: the program has to end by itself (the non-termination
penalty sees to it), as a procedure that a later task calls must return.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pbrlang.domains.minigrid.world import MiniGridWorld


class Subgoal:
    """A curriculum step's success (``MiniGridWorld.subgoal``)."""

    def before(self, world: MiniGridWorld, action: int) -> Any:
        """What the end test needs from before a grid action or an unmemoized move
        (a memoized turn or move gets None)."""
        return None

    def reward(self, world: MiniGridWorld, action: int, before: Any, terminated: bool) -> float:
        """The reward of the step just taken; keeps ``world.success``, ``raw_reward`` and ``done``."""
        raise NotImplementedError


class Event(Subgoal):
    """Met once, by the step that :meth:`met` holds after."""

    def met(self, world: MiniGridWorld, action: int, before: Any) -> bool:
        raise NotImplementedError

    def reward(self, world, action, before, terminated):
        gained = 0.0
        if not world.success and self.met(world, action, before):
            world.success, gained = True, 1.0
            world.raw_reward += float(world.env._reward())  # as MiniGrid rewards a goal
        world.done = bool(terminated)
        return gained


class Held(Subgoal):
    """Met where the run ends: the reward follows whether :meth:`holds` after each step."""

    def holds(self, env) -> bool:
        raise NotImplementedError

    def reward(self, world, action, before, terminated):
        env = world.env
        held = self.holds(env)
        world.done = bool(terminated)
        if held == world.success:
            return 0.0
        world.success, world.raw_reward = held, env._reward() if held else 0.0
        return 1.0 if held else -1.0
