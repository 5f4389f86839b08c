"""Compile the cores' numba kernels into their on-disk cache, once, at set-up.

numba compiles a kernel the first time a process calls it, and caches the machine code
under build/numba-cache/<key> (edl_core.jit: the key is the content of every source file
that holds compiled code). On a fresh clone that cache is empty, and the first process to
need a kernel compiles it: the truth's integration chain alone takes about 70 s of one
core, every kernel of a nominal run about 100 s. The tests' two workers and the bench's
node processes start side by side on a fresh clone, so each compiles the same kernels at
the same time; a clean clone's test tier measured 11 min 18 s cold against 9 min 14 s
on a warm cache (this 2-core host).

`python -m edl_bench.precompile` leaves the cache warm with what the runs, the bench's
nodes and the tests call: it flies the scripted EDL, the nominal and the drop in process,
unrecorded, the truth snapshot built every cycle as a recorded run builds it, and calls
the two kernels a run reaches outside its loop (a recorded run's hand-over to its writer
process, the right-hand side from Python). A few kernels only tests call directly compile
there. scripts/setup.sh runs it in the background, stamped with the cache's key: an edit to
a compiled module gives a new key and compiles again. It imports no ROS package (set-up
starts it before the ROS wheels are installed).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

SCENARIOS = ("scripted", "nominal", "drop")  # the truth first: its kernels are most of it


def _fly(name: str) -> int:
    """One unrecorded in-process run of `name` (its commander: the flight software or the
    scripted one), the truth snapshot formed every cycle; returns its cycles."""
    from edl_bench import cores
    from edl_bench.scenario import load_scenario

    spec = load_scenario(name)
    sim, radar = cores.make_sim(spec, 0), cores.make_radar(spec, 0)
    script = cores.make_commander(spec, sim)
    fsw = cores.make_fsw(spec, 0) if script is None else None
    while True:
        truth = sim.truth()
        imu, disc = sim.imu(), sim.discrete()
        r = radar.measure(truth) if sim.radar_power else radar.off(sim.cycle, sim.t)
        if script is not None:
            mach, agl = sim.probe()
            cmd = script.command_at(sim.cycle, sim.t, mach, agl)
        else:
            cmd = fsw.step(imu, r, disc).command
        if sim.finished:
            return sim.cycle
        sim.apply(cmd)
        sim.take_events()
        sim.advance()


def _side_paths() -> str:
    """The kernels a run reaches outside its loop: a recorded run's hand-over of each
    cycle's state to its writer process (sim_node.model.pack_cycle, edl_bench.bagproc) and
    the right-hand side called from Python (sim_node.dynamics.rhs: the modal analyses)."""
    import numpy as np

    from edl_bench import cores
    from edl_bench.scenario import load_scenario
    from sim_node import dynamics
    from sim_node.model import pack_cycle

    sim = cores.make_sim(load_scenario("drop"), 0)
    m = sim.model
    n = sim.y.shape[0] + m.ib.shape[0] + sim.diag_l.size + 2 * m.fb.shape[0]
    pack_cycle(sim.y, m.ib, sim.diag_l, m.fb, m.fb.copy(), np.empty(n, dtype=np.int64))
    dy = np.empty_like(sim.y)
    dynamics.rhs(sim.t, sim.y, m, dy, sim.diag_b.copy(), sim.diag_l.copy())
    return "the recorder's hand-over, the right-hand side from Python"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m edl_bench.precompile", description=__doc__)
    ap.add_argument(
        "--key", action="store_true", help="print the cache folder (empty: compiling off)"
    )
    args = ap.parse_args(argv)
    from edl_core import jit

    if not jit.JIT_ENABLED:  # --key: an empty line
        print("" if args.key else "compiling is off (EDL_NO_JIT or NUMBA_DISABLE_JIT)")
        return 0
    folder = Path(jit.cache_dir())
    if args.key:
        print(folder)
        return 0
    from fsw_node.kernels import warm_up

    t0 = time.perf_counter()
    warm_up()  # the flight software's kernels, as fsw_node loads them at its start
    print(f"the flight software's kernels in {time.perf_counter() - t0:.1f} s", flush=True)
    for name in SCENARIOS:
        t = time.perf_counter()
        n = _fly(name)
        print(f"{name}: {n} cycles in {time.perf_counter() - t:.1f} s", flush=True)
    print(_side_paths(), flush=True)
    kernels = len(list(folder.rglob("*.nbi")))
    print(f"{kernels} kernels cached in {folder} in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
