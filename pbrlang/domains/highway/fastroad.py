"""highway-env's road with an exact, faster neighbour search, for straight highways.

Profiling ``highway-fast-v0`` (``benchmarks/highway_speed.py``) puts over a third of a
step in ``Road.neighbour_vehicles``: every driver asks for its leader and follower in
up to three lanes at every simulation frame, and each question projects every vehicle
on the lane with numpy (``local_coordinates``, ``on_lane``).  On highway-env's straight
road (lanes along +x, ``StraightLane`` from ``(0, 4 i)`` with direction ``(1, 0)``) the
projection of a position ``(x, y)`` is ``(x - x0, y - y0)`` *exactly* (a product by 1.0
or 0.0 rounds to nothing), so the same answer comes from plain float comparisons over
the positions, read once per frame while the drivers decide (positions do not change
in ``Road.act``).  Every other road falls back to highway-env's own search.

The other half of a ``highway-v0`` step is the collision check of every pair of
vehicles in ``Road.step``; a pair whose distance exceeds the sum of their half
diagonals plus the first one's travel in ``dt`` leaves ``handle_collisions`` without
effect (its own pre-check).  ``step`` skips the pairs whose distance along x alone
already exceeds that bound by a metre, so the pairs it does check, in the same order,
are all that ever collide.
"""

from __future__ import annotations

from highway_env.road.lane import StraightLane
from highway_env.vehicle.objects import Landmark
from highway_env.road.road import Road


class FastRoad(Road):
    """A :class:`Road` whose ``neighbour_vehicles`` gives highway-env's answer, faster."""

    _frame: tuple[list, list, list] | None = None
    """(vehicles, xs, ys) read at the start of ``act``; None outside it."""

    def act(self) -> None:
        vehicles = self.vehicles
        self._frame = (vehicles, [float(v.position[0]) for v in vehicles], [float(v.position[1]) for v in vehicles])
        try:
            super().act()
        finally:
            self._frame = None

    def step(self, dt: float) -> None:
        vehicles = self.vehicles
        for vehicle in vehicles:
            vehicle.step(dt)
        xs = [float(v.position[0]) for v in vehicles]
        halves = [v.diagonal / 2 for v in vehicles]
        n = len(vehicles)
        for i, vehicle in enumerate(vehicles):
            x, reach = xs[i], halves[i] + abs(vehicle.speed) * dt + 1.0
            for j in range(i + 1, n):
                if abs(xs[j] - x) <= reach + halves[j]:
                    vehicle.handle_collisions(vehicles[j], dt)
            for other in self.objects:
                vehicle.handle_collisions(other, dt)

    def neighbour_vehicles(self, vehicle, lane_index=None):
        lane_index = lane_index or vehicle.lane_index
        if not lane_index:
            return None, None
        lane = self.network.get_lane(lane_index)
        if self.objects or self.neighbour_vehicles_connected_lanes or not _along_x(lane):
            return super().neighbour_vehicles(vehicle, lane_index)
        frame = self._frame
        if frame is None:
            vehicles = self.vehicles
            xs = [float(v.position[0]) for v in vehicles]
            ys = [float(v.position[1]) for v in vehicles]
        else:
            vehicles, xs, ys = frame
        x0, y0 = float(lane.start[0]), float(lane.start[1])
        half = lane.width / 2 + 1  # on_lane(margin=1)
        lo, hi = -lane.VEHICLE_LENGTH, lane.length + lane.VEHICLE_LENGTH
        s = float(vehicle.position[0]) - x0
        s_front = s_rear = None
        v_front = v_rear = None
        for v, x, y in zip(vehicles, xs, ys):
            if v is vehicle or isinstance(v, Landmark):
                continue
            s_v = x - x0
            if not (abs(y - y0) <= half and lo <= s_v < hi):
                continue
            if s <= s_v and (s_front is None or s_v <= s_front):
                s_front, v_front = s_v, v
            if s_v < s and (s_rear is None or s_v > s_rear):
                s_rear, v_rear = s_v, v
        return v_front, v_rear


def _along_x(lane) -> bool:
    """Whether ``lane`` is a straight lane along +x, where projection is subtraction."""
    return (type(lane) is StraightLane and lane.direction[0] == 1.0 and lane.direction[1] == 0.0
            and lane.direction_lateral[1] == 1.0 and lane.direction_lateral[0] == 0.0)
