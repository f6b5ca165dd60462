"""Gymnasium's FrozenLake as a pbrlang domain: walk over the ice to the goal, around the holes.

An example of :class:`pbrlang.domains.gymnasium.GymnasiumDomain` and of the
``pbrlang.domains`` entry point (docs/domains/writing-a-domain.md).
"""

from __future__ import annotations

import copy
from typing import TYPE_CHECKING

from pbrlang.domains.base import register
from pbrlang.domains.gymnasium import GymnasiumDomain, GymWorld

if TYPE_CHECKING:
    from gymnasium.envs.toy_text.frozen_lake import FrozenLakeEnv

LEFT, DOWN, RIGHT, UP = range(4)  # FrozenLake's actions


def _tile(world: GymWorld, dr: int, dc: int) -> str:
    """The letter of the cell next to the agent ("W" off the map)."""
    env = world.env
    r, c = divmod(env.s, env.ncol)
    r, c = r + dr, c + dc
    if not (0 <= r < env.nrow and 0 <= c < env.ncol):
        return "W"
    return env.desc[r, c].decode()


_LETTER = {"hole": "H", "goal": "G"}


def downIs(world: GymWorld, tile: "Tile") -> bool:
    return _tile(world, 1, 0) == _LETTER[tile]


def rightIs(world: GymWorld, tile: "Tile") -> bool:
    return _tile(world, 0, 1) == _LETTER[tile]


def downIsClear(world: GymWorld) -> bool:
    return _tile(world, 1, 0) not in "HW"


def rightIsClear(world: GymWorld) -> bool:
    return _tile(world, 0, 1) not in "HW"


def moveDown(world: GymWorld) -> float:
    return world.step(DOWN)


def moveRight(world: GymWorld) -> float:
    return world.step(RIGHT)


def moveLeft(world: GymWorld) -> float:
    return world.step(LEFT)


def moveUp(world: GymWorld) -> float:
    return world.step(UP)


def copy_lake(env: FrozenLakeEnv) -> FrozenLakeEnv:
    """A step writes only the position and the last action; the map and the transition
    table are shared (``copy.deepcopy`` of the env takes about 1 ms, this a few us).
    The RNG is shared too: on ice that does not slip, its draws never change a step."""
    return copy.copy(env)


def copy_slippery_lake(env: FrozenLakeEnv) -> FrozenLakeEnv:
    """As :func:`copy_lake`, with a copy of the RNG that decides where a step slips."""
    new = copy.copy(env)
    new._np_random = copy.deepcopy(env._np_random)
    return new


def make_domain(map_name: str = "4x4", slippery: bool = False) -> GymnasiumDomain:
    """FrozenLake: from the top-left corner to the goal, never onto a hole.  The env is
    imported here, not at the top: pbrlang imports this module to register it, and that
    must stay as light as the registry itself."""
    from gymnasium.envs.toy_text.frozen_lake import FrozenLakeEnv

    if slippery:
        # a slippery step draws from the env's RNG, so the state includes it
        def state(w):
            rng = w.env.np_random.bit_generator.state
            return w.env.s, w.done, rng["state"]["state"], rng["state"]["inc"]
    else:
        def state(w):
            return w.env.s, w.done

    return GymnasiumDomain(
        FrozenLakeEnv,
        env_kwargs={"map_name": map_name, "is_slippery": slippery, "render_mode": "ansi"},
        types={"Tile": ("hole", "goal")},
        predicates=[downIs, rightIs, downIsClear, rightIsClear],
        skills=[moveDown, moveRight, moveLeft, moveUp],
        horizon=100,
        copy_env=copy_slippery_lake if slippery else copy_lake,
        state=state,
        doc=f"Gymnasium FrozenLake {map_name}{' (slippery)' if slippery else ''}: reward 1 on the goal; "
            "an episode ends on the goal or in a hole.",
    )


def register_domains() -> None:
    """The ``pbrlang.domains`` entry point: pbrlang calls it when it loads its registry."""
    register("frozenlake", "pbrlang_frozenlake:make_domain",
             summary="Gymnasium FrozenLake: walk over the ice to the goal, around the holes")
