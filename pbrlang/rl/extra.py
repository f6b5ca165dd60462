"""Whether the ``rl`` extra (torch, Stable-Baselines3, sb3-contrib) is installed: only
``pbrlang baseline`` and evaluating a saved model need it, so nothing else imports them."""

from __future__ import annotations

import importlib

PACKAGES = (("torch", "torch"), ("stable_baselines3", "stable-baselines3"), ("sb3_contrib", "sb3-contrib"))
INSTALL = "pip install 'pbrlang[rl]'"


class MissingExtra(ImportError):
    """A package of the ``rl`` extra cannot be imported."""


def require(what: str) -> None:
    """Import the extra's packages, or raise MissingExtra naming the one missing and the fix."""
    for module, dist in PACKAGES:
        try:
            importlib.import_module(module)
        except ImportError:
            raise MissingExtra(f"{what} needs the rl extra ({dist} is not installed): {INSTALL}") from None
