"""Pause Python's cyclic garbage collector during a search.

A search allocates millions of small acyclic objects (program nodes, queue
entries) and keeps many alive, so the collector keeps re-scanning a large heap
and finds nothing: on CleanHouse it took a fifth of PBR_Prog's time, more in a
long-lived process (``pbrlang bench``).  Reference counting still frees
everything; peak memory was measured the same with and without the pause
(docs/benchmarks/sket_prog.md).
"""

from __future__ import annotations

import gc
from contextlib import contextmanager


@contextmanager
def paused_gc():
    """Disable the cyclic collector inside the block (nested uses are fine)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()
