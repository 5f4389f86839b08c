"""The `drop` scenario on the real bench (separate processes over DDS), read back with two
independent MCAP readers, against the analytic terminal speed and the in-process runner."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import yaml
from _bench import REPO, summary
from rosbags.highlevel import AnyReader

from edl_ros.bag import read_messages

with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    from mcap_ros2.reader import read_ros2_messages

NS = "/edl"
STREAMS = (
    "/clock",
    f"{NS}/truth/state",
    f"{NS}/imu/increment",
    f"{NS}/sensors/discrete",
    f"{NS}/radar/measurement",
    f"{NS}/fsw/command",
)


def _mcap(out: Path) -> Path:
    return next(out.glob("*.mcap"))


def _norm(o):
    """A decoded message as plain data (NaN made comparable), for exact equality."""
    if isinstance(o, (list, tuple)):
        return [_norm(x) for x in o]
    if isinstance(o, float):
        return "nan" if math.isnan(o) else o
    if isinstance(o, (int, str, bool, bytes)) or o is None:
        return o
    return {
        k: _norm(getattr(o, k))
        for k in dir(o)
        if not k.startswith("_") and not callable(getattr(o, k))
    }


def _decoded(out: Path) -> dict[str, list]:
    d: dict[str, list] = {}
    for m in read_messages(out):
        d.setdefault(m.topic, []).append(m.msg)
    return d


def test_both_readers_decode_every_topic_with_expected_counts(drop_bench):
    counts_rosbags: dict[str, int] = {}
    with AnyReader([drop_bench]) as reader:
        for conn, _t, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            counts_rosbags[conn.topic] = counts_rosbags.get(conn.topic, 0) + 1
    counts_mcap: dict[str, int] = {}
    for m in read_ros2_messages(str(_mcap(drop_bench))):
        counts_mcap[m.channel.topic] = counts_mcap.get(m.channel.topic, 0) + 1
    assert counts_rosbags == counts_mcap
    n = summary(drop_bench)["figures"]["cycles"] + 1  # cycles 0..N
    for t in STREAMS:
        assert counts_mcap[t] == n, t
    assert counts_mcap[f"{NS}/fsw/events"] == 1  # one trigger: separation
    assert counts_mcap[f"{NS}/sim/events"] == 2  # separation carried out, touchdown
    assert counts_mcap[f"{NS}/sim/status"] == 2  # running, finished
    assert counts_mcap[f"{NS}/fsw/phase"] == 2


def test_lock_step_cycles_have_no_gaps_or_repeats(drop_bench):
    d = _decoded(drop_bench)
    for t in STREAMS[1:]:
        cycles = [int(m.cycle) for m in d[t]]
        assert cycles == list(range(len(cycles))), t
    # the clock advances by exactly one cycle each time and never starts at zero
    ns = [m.clock.sec * 1_000_000_000 + m.clock.nanosec for m in d["/clock"]]
    assert ns[0] > 0
    steps = np.diff(ns)
    assert np.all(steps == steps[0]) and steps[0] == 50_000_000


def test_separation_fires_once_at_a_valid_radar_altitude(drop_bench):
    d = _decoded(drop_bench)
    seps = [e for e in d[f"{NS}/fsw/events"] if e.name == "lander_separation"]
    assert len(seps) == 1
    k = int(seps[0].cycle)
    radar = {int(m.cycle): m for m in d[f"{NS}/radar/measurement"]}
    assert radar[k].altitude_valid and radar[k].altitude <= 940.0
    # the cycle before did not qualify (the trigger has persistence 1)
    prev = radar[k - 1]
    assert not (prev.altitude_valid and prev.altitude <= 940.0)
    # the sim carried it out in the same cycle
    sim_sep = [e for e in d[f"{NS}/sim/events"] if e.name == "lander_separation"]
    assert [int(e.cycle) for e in sim_sep] == [k]


def _glenn_density(h: float) -> float:
    """NASA Glenn Mars model, written out independently of the sim (h above the datum)."""
    T = (-31.0 - 0.000998 * h) if h < 7000.0 else (-23.4 - 0.00222 * h)
    p = 0.699 * math.exp(-0.00009 * h)
    return p / (0.1921 * (T + 273.1))


def test_descent_speed_before_separation_matches_analytic_terminal_speed(drop_bench):
    """v_t = sqrt(2 m g / (rho CdS)) with CdS the parachute's CD S0 plus the capsule's
    drag area. Tolerance 2% (issue 2): the fall is quasi-steady, not steady: density rises
    by ~1 %/100 m, so the vehicle is still decelerating (about v^2/(2H) = 0.14 m/s^2, 4% of
    g, which puts the speed ~2% above v_t) and the capsule swings on its bridle."""
    d = _decoded(drop_bench)
    k = int(next(e for e in d[f"{NS}/fsw/events"] if e.name == "lander_separation").cycle)
    tr = {int(m.cycle): m for m in d[f"{NS}/truth/state"]}[k]
    cap = next(b for b in tr.bodies if b.name == "capsule")
    m_total = sum(b.mass for b in tr.bodies)
    site = yaml.safe_load((REPO / "config/site.yaml").read_text())
    h = cap.altitude_agl + site["ground_elevation"]["value"]
    rho = _glenn_density(h)
    lat = math.radians(68.2)
    a, b = 3396190.0, 3376200.0  # Mars equatorial and polar radii
    r = a * b / math.hypot(b * math.cos(lat), a * math.sin(lat)) + h
    g = 4.2828372e13 / r**2 - (7.088218e-5) ** 2 * r * math.cos(math.radians(68.2)) ** 2
    aero = yaml.safe_load((REPO / "config/vehicle/phoenix_aero.yaml").read_text())
    chute = yaml.safe_load((REPO / "config/vehicle/drop_parachute.yaml").read_text())
    cd_chute = chute["ca"]["value"][0]
    S0 = math.pi * 11.73**2 / 4
    cd_cap = (
        aero["capsule"]["table"]["rows"][0][1]
        * aero["backshell_lander"]["coefficient_scale"]["value"]
    )  # M 0.4 row (the table's lowest Mach), alpha 0
    S_cap = math.pi * 2.65**2 / 4
    v_t = math.sqrt(2 * m_total * g / (rho * (cd_chute * S0 + cd_cap * S_cap)))
    v = math.sqrt(cap.velocity_enu.x**2 + cap.velocity_enu.y**2 + cap.velocity_enu.z**2)
    assert abs(v - v_t) / v_t < 0.02, (v, v_t)


def test_inprocess_run_equals_the_bench_to_the_last_bit(drop_bench, drop_inprocess):
    a, b = _decoded(drop_bench), _decoded(drop_inprocess)
    assert sorted(a) == sorted(b)
    sep = [int(e.cycle) for e in a[f"{NS}/fsw/events"]]
    assert sep == [int(e.cycle) for e in b[f"{NS}/fsw/events"]]
    for t in a:
        if t.endswith("sim/status"):
            continue
        assert len(a[t]) == len(b[t]), t
        assert _norm(a[t]) == _norm(b[t]), f"{t} differs between bench and in-process"
    # and the last truth state is equal field by field, floats compared exactly
    ta, tb = a[f"{NS}/truth/state"][-1], b[f"{NS}/truth/state"][-1]
    for ba, bb in zip(ta.bodies, tb.bodies, strict=True):
        for f in ("position", "velocity", "angular_velocity"):
            va, vb = getattr(ba, f), getattr(bb, f)
            assert (va.x, va.y, va.z) == (vb.x, vb.y, vb.z)
    sa, sb = summary(drop_bench)["figures"], summary(drop_inprocess)["figures"]
    for key in ("separation_cycle", "touchdown_time_s", "touchdown_vertical_speed_mps"):
        assert sa[key] == sb[key], key


def test_the_loop_nodes_do_not_read_clock(drop_bench):
    """sim_node logs each topic's readers at cycle 0 (the DDS graph): /clock has the
    recorder alone (the loop's nodes set their sim clocks from their cycles: edl_ros.node),
    and each stream of the lock-step its consumer and the recorder."""
    log = (drop_bench / "logs" / "sim_node.log").read_text()
    line = next(x for x in log.splitlines() if "readers at cycle 0: " in x)
    pairs = line.split("readers at cycle 0: ", 1)[1].split(", ")
    readers = {name: int(n) for name, n in (p.rsplit(" ", 1) for p in pairs)}
    assert readers["/clock"] == 1, readers
    for topic in ("truth/state", "imu/increment", "sensors/discrete", "radar/measurement"):
        assert readers[f"{NS}/{topic}"] == 2, (topic, readers)
    assert readers[f"{NS}/fsw/command"] == 2, readers  # sim_node and the recorder
