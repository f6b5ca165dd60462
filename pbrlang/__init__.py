"""pbrlang: programming by reward — the .pbr language, its interpreter, and the PBR synthesizer."""

__version__ = "0.1.0"
