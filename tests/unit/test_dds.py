"""The DDS settings (edl_bench.dds) and the shared-memory clean-up (edl_bench.shm), without
starting DDS: the shipped profile says what the research found necessary, the
environment overrides what would undo it, the opt-in adds exactly one interface, bad
options are refused naming the problem, and only provably stale files are removed."""

from __future__ import annotations

import fcntl
import mmap
import os
import signal
import subprocess
import time
import xml.etree.ElementTree as ET

import pytest

from edl_bench import dds, shm

NS = {"d": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}


def test_the_default_profile_keeps_dds_on_loopback_and_shared_memory():
    root = ET.parse(dds.LOOPBACK_PROFILE).getroot()
    kinds = [t.text for t in root.iterfind(".//d:transport_descriptor/d:type", NS)]
    assert sorted(kinds) == ["SHM", "UDPv4"]
    allow = [i.get("name") for i in root.iterfind(".//d:allowlist/d:interface", NS)]
    assert allow == ["lo"]
    assert int(root.findtext(".//d:maxInitialPeersRange", namespaces=NS)) >= 8
    assert root.findtext(".//d:useBuiltinTransports", namespaces=NS) == "false"
    meta = [a.text for a in root.iterfind(".//d:metatrafficUnicastLocatorList//d:address", NS)]
    assert meta == ["127.0.0.1"]  # an explicit unicast locator: no multicast listener
    peers = [a.text for a in root.iterfind(".//d:initialPeersList//d:address", NS)]
    assert peers == ["127.0.0.1"]
    assert root.find(".//d:defaultUnicastLocatorList", NS) is None  # keeps SHM for data
    assert root.find(".//d:metatrafficMulticastLocatorList", NS) is None


def test_the_environment_undoes_what_would_bind_every_interface():
    base = {
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",  # rmw would add an unrestricted UDPv4
        "ROS_LOCALHOST_ONLY": "1",  # maps to LOCALHOST, whatever the range says
        "ROS_STATIC_PEERS": "192.0.2.9",
        "ROS_DISCOVERY_SERVER": "192.0.2.9:11811",
        "PATH": "/usr/bin",
    }
    env = dds.dds_env(42, dds.LOOPBACK_PROFILE, base)
    assert env["ROS_DOMAIN_ID"] == "42"
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SYSTEM_DEFAULT"
    assert env["FASTRTPS_DEFAULT_PROFILES_FILE"] == str(dds.LOOPBACK_PROFILE)
    assert os.path.isabs(env["FASTRTPS_DEFAULT_PROFILES_FILE"])
    assert env["FASTDDS_BUILTIN_TRANSPORTS"] == "SHM"  # if the profile does not load
    assert env["SKIP_DEFAULT_XML_FILE"] == "1"
    assert env["RMW_IMPLEMENTATION"] == "rmw_fastrtps_cpp"
    for k in ("ROS_LOCALHOST_ONLY", "ROS_STATIC_PEERS", "ROS_DISCOVERY_SERVER"):
        assert k not in env
    assert env["PATH"] == "/usr/bin"


def test_the_shell_snippet_sets_the_same_environment(tmp_path):
    f = tmp_path / "env.sh"
    f.write_text(dds.env_script(7, dds.LOOPBACK_PROFILE))
    start = {"ROS_LOCALHOST_ONLY": "1", "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    res = subprocess.run(
        ["bash", "-c", f"source {f} && env -0"],
        env={"PATH": os.environ["PATH"], **start},
        capture_output=True,
        check=True,
    )
    got = dict(kv.split("=", 1) for kv in res.stdout.decode().split("\0") if "=" in kv)
    assert {k: got.get(k) for k in dds.dds_vars(7, dds.LOOPBACK_PROFILE)} == dds.dds_vars(
        7, dds.LOOPBACK_PROFILE
    )
    assert "ROS_LOCALHOST_ONLY" not in got


def test_a_missing_or_broken_profile_is_refused(tmp_path):
    with pytest.raises(dds.DdsError, match="cannot be used"):
        dds.dds_env(1, tmp_path / "nope.xml")
    bad = tmp_path / "bad.xml"
    bad.write_text("<dds><profiles>")
    with pytest.raises(dds.DdsError, match=str(bad)):
        dds.dds_env(1, bad)
    with pytest.raises(dds.DdsError, match="0..232"):
        dds.dds_vars(233, dds.LOOPBACK_PROFILE)


def test_the_opt_in_profile_adds_one_interface_and_the_peers(tmp_path):
    opt = dds.DdsOptIn("eth7", ("10.0.0.2", "10.0.0.3"))
    path = tmp_path / "p.xml"
    path.write_text(dds.opt_in_profile(opt))
    root = ET.parse(path).getroot()
    allow = [i.get("name") for i in root.iterfind(".//d:allowlist/d:interface", NS)]
    assert allow == ["lo", "eth7"]
    meta = [a.text for a in root.iterfind(".//d:metatrafficUnicastLocatorList//d:address", NS)]
    assert meta == ["0.0.0.0"]  # address-less: the allow-listed interfaces only
    peers = [a.text for a in root.iterfind(".//d:initialPeersList//d:address", NS)]
    assert peers == ["127.0.0.1", "10.0.0.2", "10.0.0.3"]
    kinds = sorted(t.text for t in root.iterfind(".//d:transport_descriptor/d:type", NS))
    assert kinds == ["SHM", "UDPv4"]
    assert "OPT-IN" in path.read_text()


def _canonical(root: ET.Element) -> str:
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


@pytest.mark.parametrize("opt_in", [False, True])
def test_the_recorder_s_profile_differs_only_in_its_ports_health_check(tmp_path, opt_in):
    """The recorder's profile is the bench's (the default or the opt-in) with one element
    more: the shared-memory transport's health check, right after its type; the nodes'
    profile has none (Fast DDS's 1 s)."""
    base = dds.LOOPBACK_PROFILE
    if opt_in:
        base = tmp_path / "opt.xml"
        base.write_text(dds.opt_in_profile(dds.DdsOptIn("eth7", ("10.0.0.2",))))
    assert ET.parse(base).getroot().find(".//d:healthy_check_timeout_ms", NS) is None
    out = tmp_path / "rec"
    out.mkdir()
    path = dds.recorder_profile(base, out)
    assert path.parent == out.resolve() and path.name.endswith("_recorder.xml")
    rec = ET.parse(path).getroot()
    shm_ = [
        d
        for d in rec.iterfind(".//d:transport_descriptor", NS)
        if d.findtext("d:type", namespaces=NS) == "SHM"
    ]
    assert len(shm_) == 1
    tags = [c.tag.split("}")[1] for c in shm_[0]]
    assert tags == ["transport_id", "type", "healthy_check_timeout_ms"]
    assert int(shm_[0][2].text) == dds.RECORDER_PORT_HEALTH_CHECK_MS == 10_000
    shm_[0].remove(shm_[0][2])
    assert _canonical(rec) == _canonical(ET.parse(base).getroot())


def test_a_profile_without_one_shared_memory_transport_gets_no_recorder_profile(tmp_path):
    text = dds.LOOPBACK_PROFILE.read_text().replace("<type>SHM</type>", "<type>UDPv6</type>")
    bad = tmp_path / "bad.xml"
    bad.write_text(text)
    with pytest.raises(dds.DdsError, match="expected one SHM transport descriptor, found 0"):
        dds.recorder_profile(bad, tmp_path)


@pytest.mark.parametrize(
    "iface,peers,message",
    [
        (None, ["10.0.0.2"], "--dds-peer needs --dds-interface"),
        ("no-such-if0", [], "--dds-interface no-such-if0: no such network interface"),
        ("lo", [], "loopback is always used"),
    ],
)
def test_bad_opt_in_options_are_refused_naming_the_problem(iface, peers, message):
    with pytest.raises(dds.DdsError) as e:
        dds.opt_in(iface, peers)
    assert message in str(e.value)


@pytest.mark.parametrize(
    "peer,message",
    [
        ("flightcomputer", "not an IPv4 address"),
        ("127.0.0.1", "give the flight computer's unicast address"),
        ("239.255.0.1", "give the flight computer's unicast address"),
        ("0.0.0.0", "give the flight computer's unicast address"),
    ],
)
def test_bad_peers_are_refused(peer, message, monkeypatch):
    monkeypatch.setattr(dds, "interfaces", lambda: ["lo", "hil0"])
    monkeypatch.setattr(dds, "ipv4_address", lambda i: "10.0.0.1")
    with pytest.raises(dds.DdsError) as e:
        dds.opt_in("hil0", [peer])
    assert f"--dds-peer {peer}: {message}" in str(e.value)


def test_an_interface_without_an_address_is_refused(monkeypatch):
    monkeypatch.setattr(dds, "interfaces", lambda: ["lo", "hil0"])
    monkeypatch.setattr(dds, "ipv4_address", lambda i: None)
    with pytest.raises(dds.DdsError, match="hil0: the interface has no IPv4 address"):
        dds.opt_in("hil0", ["10.0.0.2"])


def test_the_loopback_address_is_read_from_the_interface():
    assert dds.ipv4_address("lo") == "127.0.0.1"
    assert dds.ipv4_address("no-such-if0") is None


# ---------------------------------------------------------------- shared memory clean-up
def _touch(d, *names, age_s=0.0):
    for n in names:
        p = d / n
        p.write_bytes(b"\0" * 64)
        if age_s:
            t = p.stat().st_mtime - age_s
            os.utime(p, (t, t))


def test_stale_files_go_and_live_ones_stay(tmp_path):
    seg_dead, seg_locked, seg_mapped = (f"fastrtps_{c * 16}" for c in "abc")
    port = "fastrtps_port11411"
    _touch(tmp_path, seg_dead, f"{seg_dead}_el", seg_locked, f"{seg_locked}_el")
    _touch(tmp_path, seg_mapped, f"{seg_mapped}_el", port, f"{port}_el", f"sem.{port}_mutex")
    lock = open(tmp_path / f"{seg_locked}_el")  # a live owner holds its lock
    fcntl.flock(lock, fcntl.LOCK_EX)
    f = open(tmp_path / seg_mapped, "r+b")  # a live process maps it
    m = mmap.mmap(f.fileno(), 64)
    try:
        removed = shm.remove_stale([seg_dead, seg_locked, seg_mapped, port], tmp_path)
        assert sorted(removed) == sorted(
            [seg_dead, f"{seg_dead}_el", port, f"{port}_el", f"sem.{port}_mutex"]
        )
        left = sorted(os.listdir(tmp_path))
        assert left == sorted([seg_locked, f"{seg_locked}_el", seg_mapped, f"{seg_mapped}_el"])
    finally:
        m.close()
        f.close()
        lock.close()


def test_what_the_harness_picks_for_removal(tmp_path):
    d = 5
    lo = shm.PORT_BASE + shm.DOMAIN_GAIN * d
    assert shm.domain_ports(d) == range(lo, lo + 250)
    _touch(tmp_path, f"fastrtps_port{lo + 11}", f"sem.fastrtps_port{lo + 13}_mutex")
    _touch(tmp_path, f"fastrtps_port{lo + 250 + 11}", "fastrtps_port7003")  # other domain, flow
    assert shm.domain_files(d, tmp_path) == {f"fastrtps_port{lo + 11}", f"fastrtps_port{lo + 13}"}
    _touch(tmp_path, "fastrtps_port7399_el", "sem.fastrtps_port7400_mutex")
    assert shm.flow_files(tmp_path) == {"fastrtps_port7003", "fastrtps_port7399"}
    old, new = "fastrtps_" + "1" * 16, "fastrtps_" + "2" * 16
    _touch(tmp_path, old, f"{old}_el", age_s=2 * shm.MIN_AGE_S)
    _touch(tmp_path, new, f"{new}_el")
    assert shm.old_segments(shm.MIN_AGE_S, tmp_path) == {old}


def test_held_names_the_locks_a_process_holds(tmp_path):
    seg = "fastrtps_" + "d" * 16
    _touch(tmp_path, seg, f"{seg}_el", "fastrtps_port7001_el", "unrelated_el")
    fds = [open(tmp_path / n) for n in (f"{seg}_el", "fastrtps_port7001_el", "unrelated_el")]
    try:
        assert shm.held(os.getpid(), tmp_path) == {seg, "fastrtps_port7001"}
    finally:
        for f in fds:
            f.close()


def test_the_harness_says_when_a_live_process_s_port_was_made_anew(tmp_path):
    """A port file replaced under its name while its listener lives (what Fast DDS does to
    a listener it takes for dead) is noted with the process's name, and a run that then
    fails says so in its error."""
    import sys

    from edl_bench.harness import BenchError, Harness

    base = f"fastrtps_port{99000 + os.getpid() % 900}"  # outside every Fast DDS range
    port, lock = shm.SHM_DIR / base, shm.SHM_DIR / f"{base}_el"
    port.write_bytes(b"old")
    lock.write_bytes(b"")
    hold = (
        "import fcntl, sys, time; f = open(sys.argv[1]); fcntl.flock(f, fcntl.LOCK_EX); "
        "open(sys.argv[2], 'w').close(); time.sleep(30)"
    )
    ready = tmp_path / "ready"
    try:
        with Harness(tmp_path / "out") as h:
            p = h.start("holder", [sys.executable, "-c", hold, str(lock), str(ready)])
            for _ in range(200):
                if ready.exists():
                    break
                time.sleep(0.05)
            h.sample_shm()
            assert h.port_renewals == [] and h.renewals_text() == ""
            new = shm.SHM_DIR / f"{base}.new"
            new.write_bytes(b"new")  # made while the old one exists: another inode
            os.replace(new, port)
            before = time.monotonic()
            h.sample_shm()
            assert len(h.port_renewals) == 1, h.port_renewals
            assert h.port_renewals[0].startswith(f"holder: {base} made anew at ")
            ((name, renewed, seen),) = h.port_renewed
            assert (name, renewed) == ("holder", base) and before <= seen <= time.monotonic()
            h.sample_shm()  # the same file at the next look: nothing more
            assert len(h.port_renewals) == 1
            os.kill(p.pid, signal.SIGKILL)
            while p.poll() is None:
                time.sleep(0.01)
            with pytest.raises(BenchError, match=f"Fast DDS took its listener for dead.*{base}"):
                h.watch("holder", limit_s=10.0)
    finally:
        for f in (port, lock):
            f.unlink(missing_ok=True)
