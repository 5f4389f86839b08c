"""Where the bench's DDS traffic goes: the Fast DDS profile and the environment that makes
every bench process (recorder, sim_node, radar_node, fsw_node, player) send and receive only
on this host, and the explicit opt-in for a flight computer on another host.

By default (`config/dds/loopback.xml`) user data goes over shared memory and discovery
over UDPv4 on 127.0.0.1; no socket is bound to 0.0.0.0 or to another interface. Why the
environment matters (checked on the Jazzy wheels, rmw_fastrtps_cpp / Fast DDS 2.14):
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (and ROS_LOCALHOST_ONLY=1, which maps to it) makes
rmw_fastrtps replace the transports with its own, whose UDPv4 has no interface allow-list
(0.0.0.0 and the external address get bound), so the range must be SYSTEM_DEFAULT to let
the profile decide; Fast DDS 2.14 reads the profile from FASTRTPS_DEFAULT_PROFILES_FILE only
(FASTDDS_DEFAULT_PROFILES_FILE is the 3.x name, set too), and a missing or broken profile
falls back to the builtin transports, which FASTDDS_BUILTIN_TRANSPORTS=SHM limits to shared
memory (no socket at all), so the setting fails closed.

The opt-in (`DdsOptIn`: one interface by name, flight-computer addresses as discovery
peers) derives its profile from the default one: the interface joins lo in the UDP
allow-list and the listening locators become address-less, so they bind 127.0.0.1 and
that interface's addresses only. Nothing authenticates or encrypts that traffic (the wheels
carry no DDS-Security plugin): `OPT_IN_WARNING`.

The recorder runs on a profile of its own (`recorder_profile`): the same one with its
shared-memory ports' health check at 10 s instead of 1 s (RECORDER_PORT_HEALTH_CHECK_MS
says why).

Isolation between runs on one host is by ROS_DOMAIN_ID (edl_bench.harness.DomainLease):
each domain has its own discovery ports and shared-memory port names.
"""

from __future__ import annotations

import argparse
import fcntl
import ipaddress
import os
import shlex
import socket
import struct
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

CONFIG_DIR = Path(__file__).resolve().parent.parent / "config"
LOOPBACK_PROFILE = CONFIG_DIR / "dds" / "loopback.xml"
NET_DIR = Path("/sys/class/net")

# Variables that would take discovery or transports away from the profile: removed.
DROPPED = (
    "ROS_LOCALHOST_ONLY",
    "ROS_STATIC_PEERS",
    "ROS_DISCOVERY_SERVER",
    "ROS_SUPER_CLIENT",
    "RMW_FASTRTPS_USE_QOS_FROM_XML",
    "FASTDDS_ENVIRONMENT_FILE",
)
_NS = "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"
_Q = f"{{{_NS}}}"

OPT_IN_WARNING = (
    "WARNING: DDS opt-in: the bench's processes also send and receive on {iface} ({addrs}) "
    "and announce themselves to {peers}. This traffic is neither authenticated nor "
    "encrypted (the ROS 2 wheels from PyPI have no DDS-Security plugin): anything on that "
    "network can read every topic and publish commands, fsw/command included. Use it only "
    "on a dedicated link to the flight computer."
)


class DdsError(ValueError):
    """A DDS option or profile that cannot be used; the message says which and why."""


def interfaces() -> list[str]:
    try:
        return sorted(p.name for p in NET_DIR.iterdir())
    except OSError:
        return []


def ipv4_address(iface: str) -> str | None:
    """The interface's (primary) IPv4 address, or None if it has none."""
    siocgifaddr = 0x8915
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            req = struct.pack("256s", iface.encode()[:15])
            res = fcntl.ioctl(s.fileno(), siocgifaddr, req)
        except OSError:
            return None
    return socket.inet_ntoa(res[20:24])


@dataclass(frozen=True)
class DdsOptIn:
    """DDS on one more interface than loopback, towards a flight computer on another host."""

    interface: str
    peers: tuple[str, ...] = ()

    @property
    def address(self) -> str | None:
        return ipv4_address(self.interface)

    def warning(self) -> str:
        return OPT_IN_WARNING.format(
            iface=self.interface,
            addrs=self.address or "no IPv4 address yet",
            peers=", ".join(self.peers) if self.peers else "no listed peer",
        )


def opt_in(interface: str | None, peers: Sequence[str] = ()) -> DdsOptIn | None:
    """Check the command-line opt-in; None when there is none. Raises DdsError naming the
    option and the problem."""
    peers = tuple(peers or ())
    if interface is None:
        if peers:
            raise DdsError(
                "--dds-peer needs --dds-interface: name the interface that reaches "
                f"{peers[0]} (by default the bench uses loopback and shared memory only)"
            )
        return None
    have = interfaces()
    if interface in ("lo", "127.0.0.1"):
        raise DdsError(
            f"--dds-interface {interface}: loopback is always used; name the interface "
            "towards the flight computer"
        )
    if interface not in have:
        raise DdsError(
            f"--dds-interface {interface}: no such network interface on this host "
            f"(have: {', '.join(have) or 'none'}); give its name, e.g. eth1, not an address"
        )
    if ipv4_address(interface) is None:
        raise DdsError(
            f"--dds-interface {interface}: the interface has no IPv4 address "
            f"(e.g. `ip addr add 10.0.0.1/24 dev {interface}`, `ip link set {interface} up`)"
        )
    for p in peers:
        try:
            a = ipaddress.IPv4Address(p)
        except ValueError:
            raise DdsError(
                f"--dds-peer {p}: not an IPv4 address (the flight computer's unicast address, "
                "e.g. 10.0.0.2)"
            ) from None
        if a.is_loopback or a.is_unspecified or a.is_multicast or a.is_reserved:
            raise DdsError(
                f"--dds-peer {p}: give the flight computer's unicast address "
                "(not loopback, 0.0.0.0, multicast or reserved)"
            )
    return DdsOptIn(interface, peers)


def _el(parent: ET.Element, path: str) -> ET.Element:
    found = parent.find("/".join(f"{_Q}{p}" for p in path.split("/")))
    if found is None:
        raise DdsError(f"{LOOPBACK_PROFILE}: no <{path}> in the base profile")
    return found


def _locator(address: str) -> ET.Element:
    loc = ET.Element(f"{_Q}locator")
    ET.SubElement(ET.SubElement(loc, f"{_Q}udpv4"), f"{_Q}address").text = address
    return loc


def opt_in_profile(opt: DdsOptIn, base: Path = LOOPBACK_PROFILE) -> str:
    """The opt-in profile's XML: the default one with `opt.interface` allowed beside lo,
    address-less listening locators and the peers added to the initial peers."""
    ET.register_namespace("", _NS)
    root = ET.parse(base).getroot()
    profiles = _el(root, "profiles")
    udp = [d for d in _el(profiles, "transport_descriptors") if d.findtext(f"{_Q}type") == "UDPv4"]
    if len(udp) != 1:
        raise DdsError(f"{base}: expected one UDPv4 transport descriptor, found {len(udp)}")
    allow = _el(udp[0], "interfaces/allowlist")
    ET.SubElement(allow, f"{_Q}interface", name=opt.interface)
    builtin = _el(profiles, "participant/rtps/builtin")
    meta = _el(builtin, "metatrafficUnicastLocatorList")
    for loc in list(meta):
        meta.remove(loc)
    meta.append(_locator("0.0.0.0"))  # address-less: every allow-listed interface
    peers = _el(builtin, "initialPeersList")
    for p in opt.peers:
        peers.append(_locator(p))
    ET.indent(root)
    head = (
        "<?xml version='1.0' encoding='UTF-8'?>\n"
        f"<!-- generated by edl-bench from {base.name}: OPT-IN, DDS also on interface "
        f"{opt.interface} (peers: {', '.join(opt.peers) or 'none'}); unauthenticated -->\n"
    )
    return head + ET.tostring(root, encoding="unicode") + "\n"


def write_profile(opt: DdsOptIn | None, directory: Path) -> Path:
    """The profile to use: the shipped loopback one, or the opt-in written to `directory`."""
    if opt is None:
        return check_profile(LOOPBACK_PROFILE)
    path = Path(directory) / f"dds_{opt.interface}.xml"
    path.write_text(opt_in_profile(opt))
    return check_profile(path.resolve())


# [ms] the port health check of the recorder's shared-memory ports (Fast DDS: 1000).
# Every process watches the ports it writes to and takes one whose waiting listener has
# not stirred for this long (it stirs every third of it while idle) for a dead process's:
# it marks the port broken, and the writers and the listener each make it anew under its
# name. A recorder stopped or starved for a few seconds (SIGSTOP, a debugger, a loaded
# machine) tripped the 1 s check in most such stops (7 of 9 stops of 4 s), and now and
# then the remaking left it on a port no writer used, receiving nothing more
# (tests/bench/test_recorder_stall.py).
# A port keeps the check of the process that made it, which is its listener's, so only
# the recorder's own ports get this one: 10 s lets stops of up to about 6 s pass. The
# nodes keep Fast DDS's 1 s, by which a restarted node's writers find its new port within
# a second or two (tests/bench/test_process_faults.py); the recorder is never restarted.
RECORDER_PORT_HEALTH_CHECK_MS = 10_000


def recorder_profile(profile: Path, directory: Path) -> Path:
    """`profile` with the recorder's port health check (RECORDER_PORT_HEALTH_CHECK_MS) on
    its shared-memory transport, written to `directory`: the recorder's profile."""
    ET.register_namespace("", _NS)
    root = ET.parse(check_profile(profile)).getroot()
    shm_ = [
        d for d in _el(root, "profiles/transport_descriptors") if d.findtext(f"{_Q}type") == "SHM"
    ]
    if len(shm_) != 1:
        raise DdsError(f"{profile}: expected one SHM transport descriptor, found {len(shm_)}")
    for old in shm_[0].findall(f"{_Q}healthy_check_timeout_ms"):
        shm_[0].remove(old)
    # right after <type> (the stall tests show Fast DDS applies it there)
    el = ET.Element(f"{_Q}healthy_check_timeout_ms")
    el.text = str(RECORDER_PORT_HEALTH_CHECK_MS)
    shm_[0].insert(list(shm_[0]).index(shm_[0].find(f"{_Q}type")) + 1, el)
    ET.indent(root)
    head = (
        "<?xml version='1.0' encoding='UTF-8'?>\n"
        f"<!-- generated by edl-bench from {Path(profile).name}: the recorder's, its "
        f"shared-memory ports' health check at {RECORDER_PORT_HEALTH_CHECK_MS} ms -->\n"
    )
    path = Path(directory) / f"{Path(profile).stem}_recorder.xml"
    path.write_text(head + ET.tostring(root, encoding="unicode") + "\n")
    return check_profile(path.resolve())


def check_profile(path: Path) -> Path:
    """The profile exists and parses (Fast DDS would otherwise ignore it, saying little)."""
    path = Path(path)
    if not path.is_absolute():
        raise DdsError(f"DDS profile {path}: must be an absolute path")
    try:
        ET.parse(path)
    except (OSError, ET.ParseError) as exc:
        raise DdsError(f"DDS profile {path}: cannot be used ({exc})") from None
    return path


# The variables naming the profile (Fast DDS 2.14 reads the first; the second is 3.x's).
PROFILE_VARS = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")


def dds_vars(domain_id: int, profile: Path) -> dict[str, str]:
    """The variables every bench process gets (beside removing DROPPED)."""
    if not 0 <= int(domain_id) <= 232:
        raise DdsError(f"ROS_DOMAIN_ID {domain_id}: must be in 0..232 (Fast DDS port range)")
    profile = str(check_profile(profile))
    return {
        "ROS_DOMAIN_ID": str(int(domain_id)),
        "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp",
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "SYSTEM_DEFAULT",
        **dict.fromkeys(PROFILE_VARS, profile),
        "FASTDDS_BUILTIN_TRANSPORTS": "SHM",
        "SKIP_DEFAULT_XML_FILE": "1",
    }


def dds_env(domain_id: int, profile: Path, base: Mapping[str, str] | None = None) -> dict:
    """`base` (default: this process's environment) with the bench's DDS settings."""
    env = dict(os.environ if base is None else base)
    for k in DROPPED:
        env.pop(k, None)
    env.update(dds_vars(domain_id, profile))
    return env


def env_script(domain_id: int, profile: Path) -> str:
    """The same settings as a POSIX shell snippet to `source` in each terminal."""
    lines = [
        "# edl-bench DDS environment: source this in every terminal of one bench run",
        "# (loopback and shared memory only unless the profile is an opt-in).",
        f"unset {' '.join(DROPPED)}",
    ]
    lines += [f"export {k}={shlex.quote(v)}" for k, v in dds_vars(domain_id, profile).items()]
    return "\n".join(lines) + "\n"


def domain_id_arg(text: str) -> int:
    """argparse type of --domain-id."""
    try:
        d = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if not 0 <= d <= 232:
        raise argparse.ArgumentTypeError(f"{d} is outside 0..232 (the Fast DDS port range)")
    return d


def add_dds_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--dds-interface",
        default=None,
        metavar="IFACE",
        help="OPT-IN: also use this network interface (by name) for DDS, towards a flight "
        "computer on another host; unauthenticated (default: loopback and shared memory only)",
    )
    p.add_argument(
        "--dds-peer",
        action="append",
        default=[],
        metavar="ADDR",
        help="with --dds-interface: the flight computer's IPv4 address (repeatable)",
    )
