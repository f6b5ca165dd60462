"""Karel the Robot (paper §5.1, eq. 7): a fast grid world and the LEAPS/HPRL tasks.

* :mod:`~pbrlang.domains.karel.world` -- :class:`KarelWorld`, the simulator;
* :mod:`~pbrlang.domains.karel.domain` -- the DSL's signature and :class:`KarelTask`, the tasks' base;
* :mod:`~pbrlang.domains.karel.args` -- env-arg parsers and the grid's bounds;
* :mod:`~pbrlang.domains.karel.tasks` -- the task domains, one module each (``karel-harvester``, ...);
* :mod:`~pbrlang.domains.karel.maps` -- text maps (:func:`load_map`, :func:`dump_map`);
* :mod:`~pbrlang.domains.karel.render` -- text and RGB pictures;
* :mod:`~pbrlang.domains.karel.gym_env` -- Gymnasium wrappers (imports gymnasium).

Names are resolved lazily, so importing this package costs nothing.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "KarelWorld": "world",
    "BLOCKED_MOVES": "world",
    "MAX_MARKERS": "world",
    "KAREL_SIGNATURE": "domain",
    "KarelTask": "domain",
    "TASKS": "tasks",
    "StairClimber": "tasks.stairclimber",
    "FourCorners": "tasks.fourcorners",
    "TopOff": "tasks.topoff",
    "Maze": "tasks.maze",
    "CleanHouse": "tasks.cleanhouse",
    "Harvester": "tasks.harvester",
    "DoorKey": "tasks.doorkey",
    "MapError": "maps",
    "load_map": ("maps", "load"),
    "dump_map": ("maps", "dump"),
    "render_text": "render",
    "render_rgb": "render",
    "KarelGymEnv": "gym_env",
    "register_gym_envs": "gym_env",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    target = _EXPORTS.get(name)
    if target is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    module, attr = (target, name) if isinstance(target, str) else target
    value = getattr(importlib.import_module(f"{__name__}.{module}"), attr)
    globals()[name] = value
    return value
