"""Subgoals: what a curriculum step is rewarded for, in place of MiniGrid's own success.

A step's worlds are its task's; only the success event differs (picking up the
key, opening a door, standing at a place).  A subgoal is its end test,
:meth:`Subgoal.met`, and one of two ways of rewarding it (``MiniGridWorld.step``):

- :class:`Event`: 1.0 the first time the event happens, MiniGrid's time-discounted
  reward kept as ``raw_reward``, as for reaching a goal;
- :class:`Held`: 1.0 when the test starts to hold, given back when it stops, so a
  run's reward is whether its last state passes.  For steps whose procedure a later
  one continues from: ending anywhere else after passing through the state would
  leave the caller lost.

Neither ends the episode: the program has to end by itself (the non-termination
penalty sees to it), as a procedure that a later task calls must return.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pbrlang.domains.minigrid.world import MiniGridWorld


class Subgoal:
    """A curriculum step's success (``MiniGridWorld.subgoal``)."""

    held = False
    """Whether the reward follows the test where the run ends (:class:`Held`), or the
    first time it passes (:class:`Event`)."""

    def before(self, world: MiniGridWorld, action: int) -> Any:
        """What :meth:`met` needs from before a grid action or an unmemoized move
        (a memoized turn or move gets None)."""
        return None

    def met(self, world: MiniGridWorld, action: int, before: Any) -> bool:
        """The end test, after ``action``."""
        raise NotImplementedError


class Event(Subgoal):
    """Met once, by the step after which :meth:`met` first holds."""


class Held(Subgoal):
    """Met where the run ends: the reward follows whether :meth:`met` holds after each step."""

    held = True
