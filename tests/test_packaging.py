"""Packaging: every package ships, and the grammar travels inside the wheel."""

import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

from pbrlang.lang.parser import grammar_text

ROOT = Path(__file__).parents[1]


def test_every_package_is_listed_in_pyproject():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "pbrlang").rglob("__init__.py")}
    assert found | {"pbrlang.grammars"} == listed


def test_grammar_ships_inside_the_wheel(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(ROOT)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    (wheel,) = tmp_path.glob("pbrlang-*.whl")
    with zipfile.ZipFile(wheel) as z:
        assert z.read("pbrlang/grammars/pbr.lark").decode() == grammar_text()
