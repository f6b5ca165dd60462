"""The stock ids of the simulators pbrlang wraps, as aliases of pbrlang domains.

``--env MiniGrid-DoorKey-8x8-v0`` is ``minigrid-doorkey`` with ``size=8``: the alias's
env args make the same environment as the stock id (tests/domains/test_conformance.py
compares their worlds).  Light on purpose: it imports no simulator.
"""

from __future__ import annotations

from pbrlang.domains.base import alias

for _n in (5, 6, 8, 16):
    alias(f"MiniGrid-DoorKey-{_n}x{_n}-v0", "minigrid-doorkey", size=_n)
for _size, _n in ((9, 1), (9, 2), (9, 3), (11, 5)):
    alias(f"MiniGrid-SimpleCrossingS{_size}N{_n}-v0", "minigrid-crossing", size=_size, num_crossings=_n)
    alias(f"MiniGrid-LavaCrossingS{_size}N{_n}-v0", "minigrid-lavacrossing", size=_size, num_crossings=_n)
alias("MiniGrid-MultiRoom-N2-S4-v0", "minigrid-multiroom", num_rooms=2, max_room_size=4)
alias("MiniGrid-MultiRoom-N4-S5-v0", "minigrid-multiroom", num_rooms=6, max_room_size=5)  # MiniGrid's v0 has 6 rooms
alias("MiniGrid-MultiRoom-N4-S5-v1", "minigrid-multiroom", num_rooms=4, max_room_size=5)
alias("MiniGrid-MultiRoom-N6-v0", "minigrid-multiroom", num_rooms=6, max_room_size=10)
alias("MiniGrid-LockedRoom-v0", "minigrid-lockedroom")
alias("MiniGrid-UnlockPickup-v0", "minigrid-unlockpickup")
