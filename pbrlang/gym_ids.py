"""pbrlang's domains as Gymnasium ids, registered without importing Gymnasium early.

``import pbrlang`` calls :func:`install`: if Gymnasium is imported already, every
registered domain is registered with it at once (as ``pbrlang/<domain-id>-v0``, and by
its own ``gym_id`` where it declares one); otherwise a
finder on ``sys.meta_path`` registers them right after Gymnasium's first import.  Either
way ``gymnasium.make("pbrlang/Karel-Maze-v0")`` works after ``import pbrlang``, and
``gymnasium.make("pbrlang:pbrlang/Karel-Maze-v0")`` (which imports ``pbrlang``) with no
import at all.  The entries are ``"module:class"`` strings, so no domain module is
imported until an env is made, and ``pbrlang fmt`` never pays for Gymnasium's import.
"""

from __future__ import annotations

import importlib.abc
import importlib.util
import sys
import warnings


TASK_ENV = "pbrlang.rl.env:TaskEnv"
"""The one adapter that makes any domain a Gymnasium env (:mod:`pbrlang.rl.env`)."""


def task_gym_id(domain_id: str) -> str:
    """The adapter's Gymnasium id of a domain: ``karel-maze`` -> ``pbrlang/karel-maze-v0``."""
    return f"pbrlang/{domain_id}-v0"


def register_gym_envs() -> list[str]:
    """Register every domain with Gymnasium (idempotent): its own ``gym_id`` where it
    declares one, and ``pbrlang/<domain-id>-v0`` through the adapter for every domain.
    Returns the declared ids."""
    import gymnasium

    from pbrlang.domains.base import registered

    table = gymnasium.envs.registration.registry
    ids = []
    for s in registered():
        if s.gym_id:
            if s.gym_id not in table:
                gymnasium.register(id=s.gym_id, entry_point=s.gym_entry_point, kwargs={"task": s.id})
            ids.append(s.gym_id)
        adapter_id = task_gym_id(s.id)
        if adapter_id not in table:
            gymnasium.register(id=adapter_id, entry_point=TASK_ENV, kwargs={"task": s.id})
    return ids


class _AfterGymnasium(importlib.abc.MetaPathFinder):
    """Finds ``gymnasium`` as the other finders would, and registers pbrlang's ids once
    its package has run (then leaves ``sys.meta_path``)."""

    def __init__(self) -> None:
        self._finding = False

    def find_spec(self, name, path=None, target=None):
        if name != "gymnasium" or self._finding:
            return None
        self._finding = True
        try:
            spec = importlib.util.find_spec(name)
        finally:
            self._finding = False
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        exec_module = spec.loader.exec_module

        def exec_then_register(module):
            exec_module(module)
            if self in sys.meta_path:
                sys.meta_path.remove(self)
            try:
                register_gym_envs()
            except Exception as e:  # never break the user's import of gymnasium
                warnings.warn(f"pbrlang: could not register its Gymnasium ids: {type(e).__name__}: {e}",
                              RuntimeWarning, stacklevel=2)

        spec.loader.exec_module = exec_then_register
        return spec


def install() -> None:
    """Register now if Gymnasium is loaded, else as soon as it is."""
    if "gymnasium" in sys.modules and hasattr(sys.modules["gymnasium"], "register"):
        register_gym_envs()
    elif not any(isinstance(f, _AfterGymnasium) for f in sys.meta_path):
        sys.meta_path.insert(0, _AfterGymnasium())
