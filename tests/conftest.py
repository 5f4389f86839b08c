"""Test tiers, named by what they cost (each directory is its tier; the marker is applied
here, so `-m bench`, `-m "not bench"` and the like select tiers):

- unit:        pure cores and the floor, no processes, seconds;
- integration: the cores wired in one process (whole EDLs, replays into the FSW core);
- bench:       real processes over DDS (sim_node, radar_node, fsw_node, recorder, player);
- acceptance:  the nominal EDL against the paper and the flight schedule.

Tests marked `slow` are the expensive end of a tier (the nominal on the bench, closed-loop
descent cases); `make test` runs them, `make test-fast` deselects them (-m "not slow").
Tests marked `realtime` are paced on the wall clock: `make test` runs every other test on
two workers (pytest-xdist, one file to a worker at a time), then these alone, serially,
so that their timing figures are taken on a quiet machine.

Session fixtures run each scenario once and share the output directory (bag +
summary.json + logs/): `drop_bench` / `drop_inprocess` / `drop_inprocess_again` (the
paper's first verification case, on the bench as real processes over DDS, and twice in one
process), `scripted_inprocess` (the truth flown by the scripted timeline),
`nominal_inprocess` / `nominal_bench` (the closed-loop nominal EDL; the in-process one also
writes checkpoints at mortar fire and radar lock). Under pytest-xdist all but
`drop_inprocess_again` are flown once for both workers (_bench.shared_scenario: the first
to ask flies it, the other waits for it); before, each worker flew its own (in one run:
the drop on the bench and in process, the nominal and the scripted truth, each twice)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _bench import run_scenario, shared_scenario  # noqa: E402

TIERS = ("unit", "integration", "bench", "acceptance")


def pytest_collection_modifyitems(config, items):
    for item in items:
        tier = Path(str(item.fspath)).parent.name
        if tier in TIERS:
            item.add_marker(getattr(pytest.mark, tier))


@pytest.fixture(scope="session")
def drop_bench(tmp_path_factory) -> Path:
    return shared_scenario(tmp_path_factory, "drop_bench", "drop", "bench")


@pytest.fixture(scope="session")
def drop_inprocess(tmp_path_factory) -> Path:
    return shared_scenario(tmp_path_factory, "drop_inprocess", "drop", "inprocess")


@pytest.fixture(scope="session")
def drop_inprocess_again(tmp_path_factory) -> Path:
    """A second in-process drop with the same seed (determinism checks)."""
    return run_scenario(tmp_path_factory, "drop", "inprocess")


@pytest.fixture(scope="session")
def scripted_inprocess(tmp_path_factory) -> Path:
    return shared_scenario(tmp_path_factory, "scripted_inprocess", "scripted", "inprocess")


@pytest.fixture(scope="session")
def nominal_inprocess(tmp_path_factory) -> Path:
    """Also writes checkpoints at mortar fire and after the radar's lock (checkpoints leave
    a run unchanged: tests/integration/test_checkpoint.py), for the tail tests and the
    flight computer's warm restart."""
    return shared_scenario(
        tmp_path_factory,
        "nominal_inprocess",
        "nominal",
        "inprocess",
        "--checkpoint-at",
        "mortar_fire,radar_lock",
    )


@pytest.fixture(scope="session")
def nominal_bench(tmp_path_factory) -> Path:
    return shared_scenario(tmp_path_factory, "nominal_bench", "nominal", "bench")


# the DDS environment a bench process gets (edl_bench.harness.bench_env) that a probe node
# in the test's own process needs too, to see it
DDS_ENV_KEYS = ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE",
                "FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE",
                "FASTDDS_BUILTIN_TRANSPORTS", "SKIP_DEFAULT_XML_FILE",
                "RMW_IMPLEMENTATION")  # fmt: skip


@pytest.fixture
def dds_domain():
    """A leased DDS domain: the bench's environment for it (the dict to start processes
    with), also set in this process for the test's own nodes, and put back after."""
    import os

    from edl_bench.harness import DomainLease, bench_env

    lease = DomainLease()
    env = bench_env(lease.domain_id)
    old = {k: os.environ.get(k) for k in DDS_ENV_KEYS}
    os.environ.update({k: env[k] for k in DDS_ENV_KEYS if k in env})
    try:
        yield env
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        lease.release()
