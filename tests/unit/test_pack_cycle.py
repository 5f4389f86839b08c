"""sim_node.model.pack_cycle: a cycle's state as the second process reads it
(edl_bench.bagproc), equal to the numpy form it replaced, byte for byte."""

from __future__ import annotations

import numpy as np

from sim_node.model import pack_cycle


def _numpy_form(y, ib, diag_l, fb, seen) -> bytes:
    idx = np.flatnonzero(fb.view(np.int64) != seen.view(np.int64))
    seen[idx] = fb[idx]
    return b"".join((y.tobytes(), ib.tobytes(), diag_l.tobytes(), idx.tobytes(), fb[idx].tobytes()))


def test_the_packed_cycle_is_the_numpy_form_s_bytes():
    rng = np.random.default_rng(7)
    for nl in (0, 3):
        y, ib = rng.standard_normal(19 + 13 * nl), rng.integers(-5, 5, 13)
        diag_l = rng.standard_normal((nl, 3))
        fb = rng.standard_normal(500)
        seen_a, seen_b = fb.copy(), fb.copy()
        out = np.empty(y.size + ib.size + diag_l.size + 2 * fb.size, dtype=np.int64)
        for step in range(6):
            changed = rng.choice(fb.size, size=step * 7, replace=False)
            fb[changed] = rng.standard_normal(changed.size)
            if step == 2:
                fb[10] = 0.0
            if step == 3:  # bits that compare equal as floats: a change; a NaN for it: none
                fb[10], fb[11] = -0.0, np.nan
                seen_a[11] = seen_b[11] = np.nan
            if step == 4:
                fb[11] = -np.nan  # another NaN's bits: a change
            want = _numpy_form(y, ib, diag_l, fb, seen_a)
            n = pack_cycle(y, ib, diag_l, fb, seen_b, out)
            assert out[:n].tobytes() == want, (nl, step)
            assert seen_b.tobytes() == seen_a.tobytes() == fb.tobytes()
        assert n > y.size + ib.size + diag_l.size  # the last steps changed entries
