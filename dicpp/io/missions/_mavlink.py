"""MAVLink mission items of a `Mission`, as a QGroundControl ``.plan`` and as ``QGC WPL 110``.

Items, in order (MAVLink ``MAV_CMD`` numbers; frame 3 = ``MAV_FRAME_GLOBAL_RELATIVE_ALT``,
altitude above home; frame 2 = ``MAV_FRAME_MISSION``, for commands without a
position):

* ``MAV_CMD_NAV_TAKEOFF`` (22), frame 3, above the depot at the altitude of the
  tour's first vertex after the depot (params: pitch 0, -, -, yaw NaN = keep);
* ``MAV_CMD_NAV_WAYPOINT`` (16), frame 3, at every vertex of the tour between its
  two depot visits, in flight order (param 1: the hold, `FlightOptions.hold_s` at a
  covering point, else 0; yaw NaN), and one more above the depot at the last
  vertex's altitude when that is not the last vertex itself (the return point of
  `dicpp.planning.flight`), so the way home is the checked one;
* ``MAV_CMD_IMAGE_START_CAPTURE`` (2000), frame 2, after every covering point's
  waypoint: all cameras (param 1 = 0), no interval, one image (param 3 = 1). It runs
  when the waypoint's hold ends (PX4, and ArduPilot from 4.4);
* ``MAV_CMD_NAV_RETURN_TO_LAUNCH`` (20), frame 2: the vehicle is above home already,
  so it descends and lands there (mind the autopilot's return altitude,
  PX4 ``RTL_RETURN_ALT`` / ArduPilot ``RTL_ALT``, which may make it climb first).

The ``.plan`` is QGroundControl's JSON plan (dev.qgroundcontrol.com, "Plan File
Format"): ``fileType: "Plan"``, file version 1, mission version 2 with
``firmwareType`` 12 (PX4), ``vehicleType`` 2 (quadrotor), ``cruiseSpeed`` and
``hoverSpeed`` (the flight options' horizontal speed), ``globalPlanAltitudeMode`` 1
(relative), ``plannedHomePosition`` [lat, lon, alt AMSL] of the depot, and
``SimpleItem`` items with ``autoContinue``, ``command``, ``doJumpId``, ``frame``,
``params`` (7 numbers, NaN written as null as QGC does) and, on positioned items,
``Altitude``/``AltitudeMode``/``AMSLAltAboveTerrain``. The mission's `Fence`
(`dicpp.io.missions._mission`) fills the two optional sections as QGC writes them
(its ``GeoFenceController``, ``QGCFencePolygon`` and ``RallyPointController``):
``geoFence`` version 2 with ``circles`` empty and ``polygons`` holding one
``{"version": 1, "inclusion": true, "polygon": [[lat, lon], ...]}`` (the map's four
corners, clockwise, not closed), no ``breachReturn``; ``rallyPoints`` version 2 with
one point ``[lat, lon, alt]`` above the depot, the altitude relative to home (QGC
and MAVSDK send rally points in frame 3). The plan format has no place for a
ceiling: the ``dicpp`` member's ``fence`` gives it, with the parameters that set it
(PX4 ``GF_MAX_VER_DIST``, ArduPilot ``FENCE_ALT_MAX``). That member holds the
mission's summary (flight time, checks, warnings, origin, fence, the role of every
waypoint), which QGC ignores.

``QGC WPL 110`` (mavlink.io, "File Formats") is tab-separated text: line 0 is the home
position (frame 0, absolute altitude), then one line per item: index, current,
frame, command, param 1..4, latitude, longitude, altitude, autocontinue. It has no
place for a comment, so a blocked takeoff is said only by the writer's return value
and log line, nor for a geofence or rally points (mavlink.io says so): use the
``.plan`` for those.
"""

from __future__ import annotations

import json
import math
import os

from dicpp._atomic import write_text_atomic
from dicpp.io.missions._mission import Mission
from dicpp.planning.flight import Role

__all__ = [
    "CMD_IMAGE_START_CAPTURE",
    "CMD_RTL",
    "CMD_TAKEOFF",
    "CMD_WAYPOINT",
    "FRAME_MISSION",
    "FRAME_RELATIVE",
    "mission_items",
    "plan_dict",
    "wpl_text",
    "write_plan",
    "write_wpl",
]

CMD_WAYPOINT = 16
CMD_RTL = 20
CMD_TAKEOFF = 22
CMD_IMAGE_START_CAPTURE = 2000
FRAME_GLOBAL = 0
FRAME_MISSION = 2
FRAME_RELATIVE = 3
_NAN = float("nan")
_FIRMWARE_PX4 = 12
_QUADROTOR = 2
_ALT_RELATIVE = 1  # QGC's AltitudeMode "relative to launch"


def mission_items(m: Mission) -> list[dict]:
    """The mission's items: ``command``, ``frame``, ``params`` (7 floats), ``role``.

    ``role`` is the flown-path role of a positioned item (``takeoff``, ``cover``,
    ``via``, ``return``), ``camera`` or ``rtl``.
    """
    items = []
    # the flown path's second vertex is the takeoff point, or the tour's first vertex
    # when that is straight above the depot: either way at the first altitude
    lat0, lon0 = float(m.lat[0]), float(m.lon[0])
    alt1 = float(m.rel_alt[1])
    items.append(_item(CMD_TAKEOFF, FRAME_RELATIVE, [0, 0, 0, _NAN, lat0, lon0, alt1], "takeoff"))
    for n, role in enumerate(m.roles):
        if role not in (Role.cover, Role.via, Role.ret):
            continue
        hold = m.options.hold_s if role == Role.cover else 0.0
        pos = [float(m.lat[n]), float(m.lon[n]), float(m.rel_alt[n])]
        items.append(_item(CMD_WAYPOINT, FRAME_RELATIVE, [hold, 0, 0, _NAN, *pos], str(role)))
        if role == Role.cover:
            items.append(_item(CMD_IMAGE_START_CAPTURE, FRAME_MISSION, [0, 0, 1, 0, 0, 0, 0],
                               "camera"))  # fmt: skip
    items.append(_item(CMD_RTL, FRAME_MISSION, [0] * 7, "rtl"))
    return items


def _item(command: int, frame: int, params: list, role: str) -> dict:
    return {"command": command, "frame": frame, "params": [float(p) for p in params],
            "role": role}  # fmt: skip


def _json_num(v: float):
    """A param as QGC writes it: NaN as null, integral values as ints."""
    if math.isnan(v):
        return None
    return int(v) if float(v).is_integer() and abs(v) < 2**53 else v


def plan_dict(m: Mission) -> dict:
    """The QGroundControl plan of ``m`` as a JSON-able dict (module docstring)."""
    items = []
    for n, it in enumerate(mission_items(m), start=1):
        simple = {
            "autoContinue": True,
            "command": it["command"],
            "doJumpId": n,
            "frame": it["frame"],
            "params": [_json_num(p) for p in it["params"]],
            "type": "SimpleItem",
        }
        if it["frame"] == FRAME_RELATIVE:
            simple = {"AMSLAltAboveTerrain": None, "Altitude": _json_num(it["params"][6]),
                      "AltitudeMode": _ALT_RELATIVE, **simple}  # fmt: skip
        items.append(simple)
    speed = m.options.speed_m_s
    home = [float(m.lat[0]), float(m.lon[0]), float(m.alt_amsl[0])]
    summary = m.summary() | {"item_roles": [it["role"] for it in mission_items(m)]}
    corners = [[float(a), float(b)] for a, b in zip(m.fence.lat, m.fence.lon, strict=True)]
    fence_polygon = {"inclusion": True, "polygon": corners, "version": 1}
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "dicpp",
        "mission": {
            "version": 2,
            "firmwareType": _FIRMWARE_PX4,
            "vehicleType": _QUADROTOR,
            "cruiseSpeed": speed,
            "hoverSpeed": speed,
            "globalPlanAltitudeMode": _ALT_RELATIVE,
            "plannedHomePosition": home,
            "items": items,
        },
        "geoFence": {"circles": [], "polygons": [fence_polygon], "version": 2},
        "rallyPoints": {"points": [list(m.fence.rally)], "version": 2},
        "dicpp": summary,
    }


def write_plan(m: Mission, path: str | os.PathLike) -> bool:
    """Write the ``.plan`` of ``m`` atomically; return whether the takeoff is free."""
    text = json.dumps(plan_dict(m), indent=2, allow_nan=False)
    write_text_atomic(path, text + "\n")
    return m.takeoff_free


def _wpl_num(v: float) -> str:
    return "nan" if math.isnan(v) else repr(float(v))


def wpl_text(m: Mission) -> str:
    """The ``QGC WPL 110`` text of ``m`` (module docstring)."""
    home = [0, 0, 0, 0, float(m.lat[0]), float(m.lon[0]), float(m.alt_amsl[0])]
    lines = ["QGC WPL 110", _wpl_line(0, 1, FRAME_GLOBAL, CMD_WAYPOINT, home)]
    for n, it in enumerate(mission_items(m), start=1):
        lines.append(_wpl_line(n, 0, it["frame"], it["command"], it["params"]))
    return "\n".join(lines) + "\n"


def _wpl_line(seq: int, current: int, frame: int, command: int, params) -> str:
    fields = [str(seq), str(current), str(frame), str(command)]
    fields += [_wpl_num(float(p)) for p in params] + ["1"]
    return "\t".join(fields)


def write_wpl(m: Mission, path: str | os.PathLike) -> bool:
    """Write the ``QGC WPL 110`` file of ``m`` atomically; return whether the takeoff is free."""
    write_text_atomic(path, wpl_text(m))
    return m.takeoff_free
