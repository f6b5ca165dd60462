"""pbrlang: programming by reward — the .pbr language, its interpreter, and the PBR synthesizer."""

__version__ = "0.1.0"

from pbrlang import gym_ids as _gym_ids  # noqa: E402

_gym_ids.install()
