"""The Karel tasks of LEAPS (Trivedi et al. 2021) and HPRL's DoorKey: one module each.

A task module holds the task's world (its score, kept by the world's hooks) and
its :class:`~pbrlang.domains.karel.domain.KarelTask` subclass (defaults, env
args, initial states), whose docstring is the task's description.

Sources (read, not copied): LEAPS ``karel_env/generator.py`` (initial states) and
``karel_env/karel.py`` (``_get_*_task_reward``: scores and ``done``); HPRL
``karel_env/karel_option_key2door.py`` and ``generator_option_key2door.py`` for
DoorKey.  Deviations are listed in each task's docstring and in docs/domains/karel.md.
"""

from __future__ import annotations

from pbrlang.domains.karel.domain import KarelTask
from pbrlang.domains.karel.tasks.cleanhouse import CleanHouse
from pbrlang.domains.karel.tasks.doorkey import DoorKey
from pbrlang.domains.karel.tasks.fourcorners import FourCorners
from pbrlang.domains.karel.tasks.harvester import Harvester
from pbrlang.domains.karel.tasks.maze import Maze
from pbrlang.domains.karel.tasks.stairclimber import StairClimber
from pbrlang.domains.karel.tasks.topoff import TopOff

TASKS: dict[str, type[KarelTask]] = {
    cls.id: cls for cls in (StairClimber, FourCorners, TopOff, Maze, CleanHouse, Harvester, DoorKey)
}
"""Registered id -> task class."""
