"""Reading a ``.pbr`` file: a bounded read, UTF-8 with an optional BOM, no binary input.

Files are read with a bound (:data:`MAX_SOURCE_BYTES`), so ``pbrlang check
/dev/zero`` or a huge generated file ends at once with a positioned error
instead of exhausting memory; parsing runs at roughly 100-200 KB per CPU
second (``benchmarks/parse_speed.py``), so the bound also bounds the time and
memory of a parse.
"""

from __future__ import annotations

from pathlib import Path
from typing import BinaryIO

from pbrlang.lang.errors import Diagnostic, PbrError

MAX_SOURCE_BYTES = 500_000
"""The largest program file accepted (bytes): about 20,000 lines of typical code, which
parse in about 3 CPU seconds (the worst case, 60,000 lines of ``move();``, in about 5)."""

BOM = "\ufeff"


def too_large(name: str) -> PbrError:
    return PbrError(
        Diagnostic(
            f"file is larger than {MAX_SOURCE_BYTES:,} bytes, the limit for a program",
            name,
            1,
            1,
            hint="split it into library files (import \"name\";) or generate smaller programs",
        )
    )


def read_bounded(stream: BinaryIO, name: str) -> bytes:
    """At most :data:`MAX_SOURCE_BYTES` bytes of ``stream``, else a positioned error."""
    data = stream.read(MAX_SOURCE_BYTES + 1)
    if len(data) > MAX_SOURCE_BYTES:
        raise too_large(name)
    return data


def decode(data: bytes, name: str) -> str:
    """UTF-8 text (a leading BOM is kept; :func:`pbrlang.lang.parser.parse` skips it)."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[: e.start].count(b"\n") + 1
        col = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
        raise PbrError(
            Diagnostic(f"not UTF-8 text (byte 0x{data[e.start]:02x}): is it a binary file?", name, line, col)
        ) from None


def read_source(path: str | Path) -> str:
    """Read a ``.pbr`` file as UTF-8 text, with a positioned error for binary or oversized input."""
    p = Path(path)
    try:
        with open(p, "rb") as f:
            data = read_bounded(f, str(path))
    except FileNotFoundError:
        raise PbrError(Diagnostic("no such file", str(path))) from None
    except IsADirectoryError:
        raise PbrError(Diagnostic("is a directory, not a .pbr file", str(path))) from None
    except OSError as e:
        raise PbrError(Diagnostic(f"cannot read file: {e.strerror or e}", str(path))) from None
    if p.suffix == ".toml":
        raise PbrError(Diagnostic(f"a task or curriculum file, not a .pbr program: `pbrlang synth {path}` "
                                  "synthesizes it", str(path)))
    return decode(data, str(path))
