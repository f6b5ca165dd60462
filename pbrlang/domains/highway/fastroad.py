"""highway-env's road with an exact, faster neighbour search, for straight highways.

Profiling ``highway-fast-v0`` (``benchmarks/highway_speed.py``) puts over a third of a
step in ``Road.neighbour_vehicles``: every driver asks for its leader and follower in
up to three lanes at every simulation frame, and each question projects every vehicle
on the lane with numpy (``local_coordinates``, ``on_lane``).  On highway-env's straight
road (lanes along +x, ``StraightLane`` from ``(0, 4 i)`` with direction ``(1, 0)``) the
projection of a position ``(x, y)`` is ``(x - x0, y - y0)`` *exactly* (a product by 1.0
or 0.0 rounds to nothing), so the same answer comes from plain float comparisons over
the positions, read once per frame while the drivers decide (positions do not change
in ``Road.act``): each lane's vehicles are sorted once per frame, on its first question,
and every question is a bisection.  Every other road falls back to highway-env's own
search.

The other half of a ``highway-v0`` step is the collision check of every pair of
vehicles in ``Road.step``; a pair whose distance exceeds the sum of their half
diagonals plus the first one's travel in ``dt`` leaves ``handle_collisions`` without
effect (its own pre-check).  ``step`` skips the pairs whose distance along x alone
already exceeds that bound by a metre, so the pairs it does check, in the same order,
are all that ever collide.
"""

from __future__ import annotations

from bisect import bisect_left

from highway_env.road.lane import StraightLane
from highway_env.vehicle.objects import Landmark
from highway_env.road.road import Road


class FastRoad(Road):
    """A :class:`Road` whose ``neighbour_vehicles`` gives highway-env's answer, faster."""

    _frame: tuple[list, list, list, dict] | None = None
    """(vehicles, xs, ys, lanes) read at the start of ``act``; None outside it.  ``lanes``
    maps a lane's bounds to its vehicles sorted by position, built on the lane's first query."""

    def act(self) -> None:
        vehicles = self.vehicles
        self._frame = (vehicles, [float(v.position[0]) for v in vehicles], [float(v.position[1]) for v in vehicles], {})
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
        x0, y0 = float(lane.start[0]), float(lane.start[1])
        bounds = (x0, y0, lane.width / 2 + 1, -lane.VEHICLE_LENGTH, lane.length + lane.VEHICLE_LENGTH)  # on_lane(margin=1)
        frame = self._frame
        if frame is None:
            vehicles = self.vehicles
            on_lane = _on_lane(vehicles, [float(v.position[0]) for v in vehicles],
                               [float(v.position[1]) for v in vehicles], bounds)
        else:
            on_lane = frame[3].get(bounds)
            if on_lane is None:
                on_lane = frame[3][bounds] = _on_lane(frame[0], frame[1], frame[2], bounds)
        return _nearest(on_lane, vehicle, float(vehicle.position[0]) - x0)


def _on_lane(vehicles: list, xs: list, ys: list, bounds: tuple) -> tuple[list, list]:
    """The vehicles on a lane, as (positions along it, (position, order, vehicle)), sorted:
    the vehicles highway-env's search would consider there, in the order of its answer."""
    x0, y0, half, lo, hi = bounds
    rows = []
    for order, (v, x, y) in enumerate(zip(vehicles, xs, ys)):
        s_v = x - x0
        if abs(y - y0) <= half and lo <= s_v < hi and not isinstance(v, Landmark):
            rows.append((s_v, order, v))
    rows.sort(key=lambda r: (r[0], r[1]))
    return [r[0] for r in rows], rows


def _nearest(on_lane: tuple[list, list], vehicle, s: float):
    """highway-env's answer from a sorted lane: the nearest vehicle at or ahead of ``s``
    (of equal positions the last in road order, as its scan keeps the last) and the
    nearest strictly behind (the first in road order)."""
    keys, rows = on_lane
    i = bisect_left(keys, s)
    front = None
    j = i
    while j < len(rows) and rows[j][2] is vehicle:
        j += 1
    if j < len(rows):
        s_front = rows[j][0]
        for k in range(j, len(rows)):
            if rows[k][0] != s_front:
                break
            if rows[k][2] is not vehicle:
                front = rows[k][2]
    rear = None
    if i > 0:
        s_rear = rows[i - 1][0]
        k = i - 1
        while k > 0 and rows[k - 1][0] == s_rear:
            k -= 1
        rear = rows[k][2]
    return front, rear


def _along_x(lane) -> bool:
    """Whether ``lane`` is a straight lane along +x, where projection is subtraction."""
    return (type(lane) is StraightLane and lane.direction[0] == 1.0 and lane.direction[1] == 0.0
            and lane.direction_lateral[1] == 1.0 and lane.direction_lateral[0] == 0.0)
