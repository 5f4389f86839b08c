"""What the truth shows to standard tools: its frames as tf (/tf, /tf_static) and the flight
train as 3D markers (viz/markers). ROS-free: truth in, edl_core.views dataclasses out;
sim_node publishes them and the in-process runner records the same bytes.

The frame tree (docs/frames.md has the axes and origins, and a picture)::

    mci ── mcmf ── enu ── <every body>: origin its CG, body axes
                            ├─ capsule_structure (under the body carrying the lander)
                            │    ├─ imu
                            │    └─ radar_antenna ── radar_beam_<i>
                            └─ parachute_structure (under the parachute)

On /tf every cycle: mcmf (Mars' spin), the bodies, the two structural frames. On
/tf_static once: enu in mcmf, imu, radar_antenna, the beams.

Dynamic transforms are stamped with the cycle's time; static ones with the start time.
The structural frame of the lander's carrier (capsule, then the lander) moves to the new
carrier at lander separation: tf allows a frame a new parent, each transform names it.

Markers (frame enu, one array a cycle, opening with DELETEALL so that bodies gone since,
the bagged parachute for one, leave nothing behind): the lines as one LINE_LIST coloured by
tension (grey when slack), each body as a cylinder along its axis (display sizes), and,
while the radar is powered, each beam from the antenna to where it meets the ground (the
truth's ray, not the radar's measurement) or to the radar's maximum range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from edl_core.contract import BodyTruth, Truth
from edl_core.frames import enu_axes_fixed
from edl_core.names import Body, Frame, radar_beam_frame
from edl_core.params import ListOf, ParameterError, Qty, read_yaml, validate
from edl_core.rotation import dcm_from_quat, quat_from_dcm, quat_mul, rpy_to_dcm
from edl_core.views import (
    ADD,
    ARROW,
    CYLINDER,
    DELETEALL,
    LINE_LIST,
    Color,
    CompressedImage,
    Duration,
    Header,
    Marker,
    MarkerArray,
    MeshFile,
    Pose,
    Transform,
    Transforms,
    TransformStamped,
)

from .train import Environment
from .vehicle import LineDef, Vehicle

# The part of the radar parameter file the truth reads for the frames (radar_node owns the
# file and its full schema; this is the same keys, validated the same way).
RADAR_MOUNT_SCHEMA = {
    "mount_position": Qty("m", shape=(3,)),
    "mount_rpy": Qty("deg", shape=(3,)),
    "beams": ListOf(
        {
            "cant": Qty("deg", min=0, max=90),
            "clock": Qty("deg", min=-360, max=360),
            "beamwidth": Qty("deg", min=0, min_exclusive=True, max=90),
        },
        min_len=1,
    ),
    "max_range": Qty("m", min=0, min_exclusive=True),
}

# Display sizes of the bodies [m] (diameter, length along the axis), for the 3D view only.
# The aeroshell diameter comes from the vehicle's reference area, the canopy's from the
# parachute's nominal diameter; the rest are round numbers of the right order.
_DISPLAY = {
    Body.HEATSHIELD: (None, 0.3),
    Body.BACKSHELL: (None, 1.0),
    Body.LANDER: (1.5, 1.0),
    Body.JUNCTION: (0.3, 0.3),
    Body.PARACHUTE_BAG: (0.5, 0.8),
}
_BODY_COLORS = {
    Body.CAPSULE: Color(0.85, 0.55, 0.25, 0.9),
    Body.HEATSHIELD: Color(0.55, 0.3, 0.15, 0.9),
    Body.BACKSHELL: Color(0.8, 0.8, 0.8, 0.9),
    Body.LANDER: Color(0.95, 0.85, 0.3, 1.0),
    Body.PARACHUTE: Color(0.95, 0.95, 0.95, 0.6),
}
_Q_Z_TO_X = np.array([0.0, math.sin(math.pi / 4), 0.0, math.cos(math.pi / 4)])  # Ry(+90 deg)
TENSION_FULL_SCALE = 50e3  # [N] red at and above this tension (the opening peak is ~45 kN)
LINE_WIDTH = 0.08  # [m]
BEAM_WIDTH = 0.15  # [m]
_SLACK = Color(0.6, 0.6, 0.6, 1.0)
_BEAM = Color(0.2, 0.6, 1.0, 0.8)


@dataclass(frozen=True)
class RadarMount:
    position: np.ndarray  # [m] antenna phase centre, capsule structural frame
    rotation: np.ndarray  # antenna -> structural
    beams: np.ndarray  # [n, 2] cant, clock [rad]
    max_range: float  # [m]

    @classmethod
    def from_file(cls, path: str | Path) -> RadarMount:
        raw = read_yaml(path)
        sub = {k: raw[k] for k in RADAR_MOUNT_SCHEMA if isinstance(raw, dict) and k in raw}
        problems: list[str] = []
        d = validate(RADAR_MOUNT_SCHEMA, sub, "", problems)
        if problems:
            raise ParameterError(path, problems)
        return cls(
            np.asarray(d["mount_position"], float),
            rpy_to_dcm(d["mount_rpy"]),
            np.array([[float(b["cant"]), float(b["clock"])] for b in d["beams"]]),
            float(d["max_range"]),
        )

    def beam_rotation(self, i: int) -> np.ndarray:
        """Beam frame -> antenna: x along the boresight (cant off the antenna x axis,
        clocked about it from +y toward +z), as Rx(clock) Rz(cant)."""
        return _beam_rotation(*self.beams[i])

    def boresights(self) -> np.ndarray:
        """[n, 3] the beams' unit boresights in the capsule structural frame."""
        return np.array(
            [self.rotation @ self.beam_rotation(i)[:, 0] for i in range(len(self.beams))]
        )


def _beam_rotation(cant: float, clock: float) -> np.ndarray:
    c, s = math.cos(cant), math.sin(cant)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    c, s = math.cos(clock), math.sin(clock)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    return rx @ rz


def _tf(stamp: int, parent: str, child: str, p, q) -> TransformStamped:
    return TransformStamped(
        Header(stamp, str(parent)),
        str(child),
        Transform(np.asarray(p, dtype=float), np.asarray(q, dtype=float)),
    )


def _carrier(truth: Truth) -> BodyTruth | None:
    return next((b for b in truth.bodies if Body.LANDER in b.parts), None)


class SceneViews:
    """Frames and markers of the truth; build once per run, call once per cycle."""

    def __init__(self, env: Environment, vehicle: Vehicle, radar: RadarMount | None = None):
        self.env = env
        self.omega = env.planet.rotation_rate
        self.vehicle = vehicle
        self.radar = radar
        A = enu_axes_fixed(env.site.latitude, env.site.longitude)
        self._enu_in_mcmf = (env.site.origin_fixed(env.planet), quat_from_dcm(A.T))
        self._imu_q = quat_from_dcm(rpy_to_dcm(vehicle.imu_rpy))
        ca = vehicle.capsule_aero
        self.aeroshell_diameter = 2.0 * math.sqrt(ca.ref_area / math.pi)
        self.canopy_diameter = float(vehicle.parachute["nominal_diameter"])
        self._boresights = radar.boresights() if radar is not None else np.zeros((0, 3))

    @classmethod
    def from_files(
        cls, env: Environment, vehicle: Vehicle, radar_file: str | Path | None
    ) -> SceneViews:
        return cls(env, vehicle, RadarMount.from_file(radar_file) if radar_file else None)

    # ------------------------------------------------------------------ tf
    def static(self, stamp: int) -> Transforms:
        """/tf_static: ENU in MCMF, the IMU and the radar antenna and beams."""
        p, q = self._enu_in_mcmf
        out = [
            _tf(stamp, Frame.MCMF, Frame.ENU, p, q),
            _tf(stamp, Frame.CAPSULE_STRUCTURE, Frame.IMU, self.vehicle.imu_position, self._imu_q),
        ]
        if self.radar is not None:
            r = self.radar
            ant = Frame.RADAR_ANTENNA
            out.append(
                _tf(stamp, Frame.CAPSULE_STRUCTURE, ant, r.position, quat_from_dcm(r.rotation))
            )
            for i in range(len(r.beams)):
                q = quat_from_dcm(r.beam_rotation(i))
                out.append(_tf(stamp, ant, radar_beam_frame(i), np.zeros(3), q))
        return Transforms(out)

    def frames(self, truth: Truth, stamp: int) -> Transforms:
        """/tf of one cycle: MCMF in MCI, every body in ENU, the structural frames."""
        half = 0.5 * self.omega * truth.t
        out = [
            _tf(
                stamp,
                Frame.MCI,
                Frame.MCMF,
                np.zeros(3),
                np.array([0.0, 0.0, math.sin(half), math.cos(half)]),
            )
        ]
        for b in truth.bodies:
            out.append(_tf(stamp, Frame.ENU, b.name, b.position_enu, b.orientation_enu))
        c = _carrier(truth)
        if c is not None:  # the structural origin (the nose) in the carrier's body axes
            out.append(
                _tf(stamp, c.name, Frame.CAPSULE_STRUCTURE, -np.asarray(c.cg_station), _Q_ID)
            )
        ch = truth.body(Body.PARACHUTE)
        if ch is not None:
            out.append(
                _tf(stamp, ch.name, Frame.PARACHUTE_STRUCTURE, -np.asarray(ch.cg_station), _Q_ID)
            )
        return Transforms(out)

    # ------------------------------------------------------------------ markers
    def markers(self, truth: Truth, stamp: int, lines: list[LineDef]) -> MarkerArray:
        """viz/markers of one cycle (frame enu); `lines` the train's line definitions
        (their attachment points), matched to the truth's lines by name."""
        h = Header(stamp, Frame.ENU)
        out = [_marker(h, action=DELETEALL)]
        bodies = {b.name: b for b in truth.bodies}
        defs = {ln.name: ln for ln in lines}
        pts, cols = [], []
        rot: dict[str, np.ndarray] = {}  # each body's rotation, once per call
        for ln in truth.lines:
            d = defs.get(ln.name)
            a, b = bodies.get(ln.body_a), bodies.get(ln.body_b)
            if d is None or a is None or b is None:
                continue
            col = _SLACK if ln.slack else _tension_color(ln.tension)
            pts += [_point(a, d.point_a, rot), _point(b, d.point_b, rot)]
            cols += [col, col]
        out.append(
            _marker(
                h, "lines", 0, LINE_LIST, scale=np.array([LINE_WIDTH, 0.0, 0.0]), points=pts,
                colors=cols,
            )
        )  # fmt: skip
        out.append(self._beams(truth, h, rot))
        for i, b in enumerate(truth.bodies):
            out.append(self._body(b, h, i))
        return MarkerArray(out)

    def _body(self, b: BodyTruth, h: Header, i: int) -> Marker:
        if b.name == Body.PARACHUTE:
            dia, length = self.canopy_diameter, 0.3 * self.canopy_diameter
        elif b.name == Body.CAPSULE:
            dia, length = self.aeroshell_diameter, 1.2
        else:
            dia, length = _DISPLAY.get(b.name, (0.5, 0.5))
            dia = self.aeroshell_diameter if dia is None else dia
        q = quat_mul(np.asarray(b.orientation_enu, float), _Q_Z_TO_X)
        return _marker(
            h,
            "bodies",
            i,
            CYLINDER,
            pose=Pose(np.asarray(b.position_enu, float), q),
            scale=np.array([dia, dia, length]),
            color=_BODY_COLORS.get(b.name, _BODY_COLOR),
        )

    def _beams(self, truth: Truth, h: Header, rot: dict | None = None) -> Marker:
        m = _marker(h, "radar_beams", 0, LINE_LIST, scale=np.array([BEAM_WIDTH, 0.0, 0.0]))
        c = _carrier(truth)
        if self.radar is None or c is None or not truth.radar_power:
            return m
        R = dcm_from_quat(np.asarray(c.orientation_enu, float))  # body -> ENU
        p0 = _point(c, self.radar.position, rot)
        up = p0 + np.asarray(self.env.origin_enu)  # relative to Mars' centre
        g = self.env.ground_radius
        for b in self._boresights:
            d = R @ b
            s = _ray_to_sphere(up, d, g)
            s = self.radar.max_range if not math.isfinite(s) else min(s, self.radar.max_range)
            m.points += [p0, p0 + s * d]
            m.colors += [_BEAM, _BEAM]
        return m


# A Marker's defaults, made once: the encoder only reads them, and nothing edits a marker's
# pose, colour, lifetime, texture or mesh after it is built (its points and colours lists
# are its own). Marker(h, ...) with its default factories costs ~7 us; this ~1 us.
_POSE0 = Pose()
_SCALE1 = np.ones(3)
_COLOR1 = Color()
_BODY_COLOR = Color(0.7, 0.7, 0.9, 0.9)
_LIFETIME0 = Duration()
_TEXTURE0 = CompressedImage()
_MESH0 = MeshFile()


def _marker(
    h: Header,
    ns: str = "",
    mid: int = 0,
    mtype: int = ARROW,
    action: int = ADD,
    pose: Pose = _POSE0,
    scale: np.ndarray = _SCALE1,
    color: Color = _COLOR1,
    points: list | None = None,
    colors: list | None = None,
) -> Marker:
    """Marker(h, ns, mid, mtype, action, ...) with the other fields at their defaults."""
    return Marker(
        h, ns, mid, mtype, action, pose, scale, color, _LIFETIME0, False,
        [] if points is None else points, [] if colors is None else colors, "", _TEXTURE0, [],
        "", "", _MESH0, False,
    )  # fmt: skip


_Q_ID = np.array([0.0, 0.0, 0.0, 1.0])


def _point(b: BodyTruth, station: np.ndarray, rot: dict | None = None) -> np.ndarray:
    """ENU position of a point given in the body's structural frame (a 3-DOF body: its CG);
    `rot` keeps each body's rotation matrix for the next point of the same body."""
    p = np.asarray(b.position_enu, float)
    if b.dof != 6:
        return p
    R = None if rot is None else rot.get(b.name)
    if R is None:
        R = dcm_from_quat(np.asarray(b.orientation_enu, float))
        if rot is not None:
            rot[b.name] = R
    return p + R @ (np.asarray(station, float) - np.asarray(b.cg_station, float))


def _tension_color(tension: float) -> Color:
    f = min(max(tension / TENSION_FULL_SCALE, 0.0), 1.0)
    return Color(f, 1.0 - 0.7 * f, 0.1, 1.0)


def _ray_to_sphere(p: np.ndarray, d: np.ndarray, radius: float) -> float:
    """Distance along the unit ray p + s d (p relative to the sphere's centre) to the
    sphere, +inf if it misses (or points away)."""
    b = float(p @ d)
    c = float(p @ p) - radius * radius
    disc = b * b - c
    if disc < 0.0:
        return math.inf
    s = -b - math.sqrt(disc)
    return s if s >= 0.0 else math.inf
