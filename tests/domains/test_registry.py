"""The registry: domains from other packages (entry points), aliases, close matches, and
Gymnasium ids registered by ``import pbrlang`` without importing a simulator."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from pbrlang.domains import base
from pbrlang.domains.base import make, registered


@pytest.fixture
def scratch_registry(monkeypatch):
    """A registry copy whose plugins load again; the real one is left as it was."""
    registered()
    monkeypatch.setattr(base, "_REGISTRY", dict(base._REGISTRY))
    monkeypatch.setattr(base, "_plugins_loaded", False)
    monkeypatch.setattr(base, "_plugins_done", set())


def _distribution(root, name: str, entry_points: dict[str, str], modules: dict[str, str]) -> None:
    """A throwaway installed distribution: its modules and a dist-info with entry points."""
    info = root / f"{name}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    lines = "".join(f"{k} = {v}\n" for k, v in entry_points.items())
    (info / "entry_points.txt").write_text(f"[{base.ENTRY_POINT_GROUP}]\n{lines}")
    for module, source in modules.items():
        (root / f"{module}.py").write_text(textwrap.dedent(source))


def test_an_installed_package_registers_domains_through_the_entry_point(tmp_path, monkeypatch, scratch_registry):
    _distribution(tmp_path, "throwaway_domains", {
        "small-mazes": "throwaway_domains:register_domains",  # a callable
        "big-mazes": "throwaway_big",  # a module whose import registers
    }, {
        "throwaway_domains": """
            from pbrlang.domains.base import register

            def register_domains():
                register("throwaway-maze", "pbrlang.domains.karel.tasks.maze:Maze", summary="a small maze", size=6)
            """,
        "throwaway_big": """
            from pbrlang.domains.base import register

            register("throwaway-big-maze", "pbrlang.domains.karel.tasks.maze:Maze", size=20)
            """,
    })
    monkeypatch.syspath_prepend(str(tmp_path))
    ids = {s.id for s in registered()}
    assert {"throwaway-maze", "throwaway-big-maze", "karel-maze"} <= ids
    d = make("throwaway-maze")
    assert d.id == "throwaway-maze" and (d.height, d.width) == (6, 6)
    assert make("throwaway-big-maze").height == 20


def test_a_broken_plugin_is_named_in_a_warning_and_skipped(tmp_path, monkeypatch, scratch_registry):
    _distribution(tmp_path, "throwaway_broken", {
        "broken": "throwaway_broken:register_domains",
        "missing": "throwaway_nowhere:register",
    }, {"throwaway_broken": "def register_domains():\n    raise RuntimeError('no simulator here')\n"})
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.warns(RuntimeWarning) as caught:
        ids = {s.id for s in registered()}
    messages = " | ".join(str(w.message) for w in caught)
    assert "'broken' (throwaway_broken:register_domains)" in messages and "no simulator here" in messages
    assert "'missing' (throwaway_nowhere:register)" in messages
    assert "karel-maze" in ids


def test_aliases_name_a_domain_with_env_args():
    d = make("MiniGrid-DoorKey-5x5-v0")
    assert d.id == "minigrid-doorkey" and d.env_args == {"size": 5}
    assert make("MiniGrid-DoorKey-5x5-v0", max_steps=40).env_args == {"size": 5, "max_steps": 40}
    assert make("pbrlang/Karel-Maze-v0").id == "karel-maze"
    assert make("MiniGrid-DoorKey-5x5-v0", size=5).env_args == {"size": 5}
    with pytest.raises(base.BadEnvArg, match="fixes size=5; for other values use minigrid-doorkey"):
        make("MiniGrid-DoorKey-5x5-v0", size=16)  # not a 16x16 room under the 5x5 name
    assert base.spec("MiniGrid-LockedRoom-v0").id == "minigrid-lockedroom"
    ids = {s.id for s in registered()}
    assert all(a.domain in ids and a.id not in ids for a in base.aliases())


def test_close_matches_of_an_unknown_id():
    assert base.close_matches("minigrid-doorky")[0] == "minigrid-doorkey"
    assert base.close_matches("MiniGrid-DoorKey-8x8-v1")[0] == "MiniGrid-DoorKey-8x8-v0"
    assert base.close_matches("karel_maze")[0] == "karel-maze"
    assert base.close_matches("zzzzzzzzzzzz") == []
    with pytest.raises(base.UnknownDomain):
        make("minigrid-doorky")


def test_register_refuses_a_malformed_entry():
    with pytest.raises(ValueError, match="module:callable"):
        base.register("bad", "no_colon_here")
    with pytest.raises(ValueError, match="go together"):
        base.register("bad", "m:f", gym_id="pbrlang/Bad-v0")
    with pytest.raises(ValueError, match="group"):
        base.register("bad", "m:f", group="misc")
    assert "bad" not in {s.id for s in registered()}


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True)


def test_import_pbrlang_imports_no_simulator_and_gymnasium_ids_need_no_domain_import():
    r = _python("""
        import sys
        import pbrlang
        heavy = ("gymnasium", "minigrid", "torch", "numpy", "highway_env", "mujoco")
        bad = [m for m in sys.modules if m.split(".")[0] in heavy or m.startswith("pbrlang.domains.")]
        assert not bad, bad
        import importlib.util
        assert importlib.util.find_spec("gymnasium")  # a look that imports nothing changes nothing
        import gymnasium  # after pbrlang: its ids are registered once gymnasium is imported
        env = gymnasium.make("pbrlang/Karel-Maze-v0")
        assert env.reset(seed=0)[0].shape == (8, 8, 16)
        bad = [m for m in sys.modules if m.split(".")[0] in ("minigrid", "torch", "highway_env") or "toy_text" in m]
        assert not bad, bad
        """)
    assert r.returncode == 0, r.stderr
    r = _python("""
        import gymnasium  # before pbrlang
        import pbrlang
        assert gymnasium.make("pbrlang/Karel-Harvester-v0").reset(seed=0)[0].shape == (8, 8, 16)
        """)
    assert r.returncode == 0, r.stderr
    r = _python("""
        import gymnasium
        assert gymnasium.make("pbrlang:pbrlang/Karel-Maze-v0", size=10).reset(seed=0)[0].shape == (10, 10, 16)
        """)
    assert r.returncode == 0, r.stderr


def test_a_plugin_imported_first_by_the_user_still_registers(tmp_path):
    """``import plugin`` (which imports Gymnasium and pbrlang; either looks up the domains to
    register their Gymnasium ids) in a fresh interpreter once ran the plugin's entry point on its half-imported module: a warning,
    and its domain stayed unknown."""
    import subprocess
    import sys

    _distribution(tmp_path, "first_plugin", {"first": "first_plugin:register_domains"}, {
        "first_plugin": """
            import gymnasium  # as a Gymnasium plugin does: pbrlang registers its gym ids then

            from pbrlang.domains.base import register

            def register_domains():
                register("first-maze", "pbrlang.domains.karel.tasks:Maze", summary="a small maze", size=6)
            """,
    })
    code = ("import first_plugin\nfrom pbrlang.domains.base import make\n"
            "print(make('first-maze').height)\n")
    r = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-c", code], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path, env={**__import__("os").environ, "PYTHONPATH": str(tmp_path)})
    assert r.returncode == 0 and r.stdout.strip() == "6", r.stderr
    assert "failed to load" not in r.stderr
