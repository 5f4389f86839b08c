"""edl_bench.precompile: the set-up's compile of the kernels into their cache."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def _key(**env) -> str:
    base = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "EDL_NO_JIT")}
    res = subprocess.run(
        [sys.executable, "-m", "edl_bench.precompile", "--key"],
        cwd=REPO,
        env={**base, **env},
        capture_output=True,
        text=True,
        check=True,
    )
    return res.stdout.strip()


def test_the_key_is_the_cache_folder_the_kernels_use(tmp_path):
    from edl_core import jit

    key = _key()  # the folder keyed on the compiled modules' sources
    assert Path(key).parent == REPO / "build" / "numba-cache"
    assert key == jit._cache_dir()  # this process's sources: the same key
    assert _key(NUMBA_CACHE_DIR=str(tmp_path)) == str(tmp_path)
    assert _key(EDL_NO_JIT="1") == ""  # compiling off: nothing to stamp


def test_a_flight_of_the_precompile_is_the_whole_run():
    """The drop flown as the set-up flies it (the truth snapshot every cycle) ends where the
    in-process run ends."""
    from edl_bench import precompile
    from edl_bench.inprocess import run_inprocess
    from edl_bench.scenario import load_scenario

    assert precompile._fly("drop") == run_inprocess(load_scenario("drop"), 0, None)["cycles"]
