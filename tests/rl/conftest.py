"""The example plugin (examples/frozenlake/), a domain with no raw observation, registered
for one test and gone after it."""

import sys
from pathlib import Path
from unittest import mock

import pytest

from pbrlang.domains import base

EXAMPLE = Path(__file__).parents[2] / "examples" / "frozenlake"


@pytest.fixture
def frozenlake():
    sys.path.insert(0, str(EXAMPLE))
    try:
        import pbrlang_frozenlake
    finally:
        sys.path.remove(str(EXAMPLE))
    base.registered()
    with mock.patch.dict(base._REGISTRY):
        pbrlang_frozenlake.register_domains()
        yield
