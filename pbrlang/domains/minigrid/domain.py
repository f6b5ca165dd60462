"""The MiniGrid domain: a MiniGrid environment class and its settings as a pbrlang Domain.

A task subclasses :class:`MiniGridTask` with ``make_env`` (the environment) and
``ARGS`` (the env args it takes, each with the values MiniGrid can lay out); a
curriculum step also sets ``SUBGOAL`` and may ``prepare`` its start.  Reward: a
skill call returns 1.0 when it completes the task (reaching the goal; in
UnlockPickup, picking up the box), as the paper counts success; MiniGrid's own
time-discounted reward is kept as ``world.raw_reward``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from pbrlang.domains.base import BadEnvArg, Domain
from pbrlang.domains.minigrid import dsl
from pbrlang.domains.minigrid.subgoal import Subgoal
from pbrlang.domains.minigrid.world import MiniGridWorld, probe, state


@dataclass(frozen=True)
class Values:
    """The values an env arg may take (a range), and why, where it is not plain."""

    range: range
    why: str = ""

    def describe(self) -> str:
        r = self.range
        if r.step == 1:
            return f"{r.start}..{r[-1]}"
        return f"{r.start}, {r.start + r.step}, ..., {r[-1]}"


MAX_STEPS = Values(range(1, 2**63))
"""MiniGrid's episode length, which every task takes (the domain's horizon)."""


def _no_observation():
    return None


class MiniGridTask(Domain):
    """A MiniGrid task: an environment class and its settings."""

    signature = dsl.MINIGRID_SIGNATURE
    ARGS: dict[str, Values] = {}
    """Env args this task takes (besides ``max_steps``), with their values: a grid's
    size is bounded, as MiniGrid lays out and allocates whatever it is given."""
    CACHE = 512
    """Initial states kept (seed -> state); a reset copies one."""
    SUBGOAL: Subgoal | None = None
    """A curriculum step's success event; None: MiniGrid's own."""

    def __init__(self, **env_args: Any):
        takes = {**self.ARGS, "max_steps": MAX_STEPS}
        unknown = sorted(set(env_args) - set(takes))
        if unknown:
            raise BadEnvArg(f"unknown env arg {unknown[0]!r}; {self.id or type(self).__name__} takes: "
                            f"{', '.join(sorted(takes))}")
        for k, v in env_args.items():
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise BadEnvArg(f"env arg {k}={v!r} must be a positive integer")
            values = takes[k]
            if v not in values.range:
                raise BadEnvArg(f"env arg {k}={v!r} is out of range: {self.id or type(self).__name__} takes "
                                f"{k} = {values.describe()}" + (f" ({values.why})" if values.why else ""))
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
        return dsl.predicate(name)

    def skill(self, name: str) -> Callable[..., float]:
        return dsl.skill(name)

    def abstraction(self) -> Callable[[MiniGridWorld], int]:
        """The same bits as :meth:`Domain.abstraction`, from one look in each direction
        (:func:`dsl.abstraction`)."""
        return dsl.abstraction(self.signature)

    def cycle_keys(self):
        return probe, state

    def episode_extras(self, world: MiniGridWorld) -> dict[str, float]:
        return {"raw_reward": world.raw_reward}

    def is_success(self, world: MiniGridWorld, total_reward: float) -> bool:
        return world.success

    def render_text(self, world: MiniGridWorld) -> str:
        return world.env.pprint_grid()

    def render_rgb(self, world: MiniGridWorld):
        return world.env.get_frame(highlight=False)
