"""edl_core.jit.borrow: an array as a view with no owner (compiled code then counts no
references on it or on its views). It reads and writes the same memory as the array it
was made from, with the same shape and strides; the Model the kernels remake from the
flat buffers (sim_node.model.from_flat) is made of such views, so what a kernel writes
into a Model field (the junction's warm start, its counters) is in the buffers after it."""

from __future__ import annotations

import numpy as np

from edl_bench import cores
from edl_bench.scenario import load_scenario
from edl_core.jit import borrow, njit
from sim_node.model import from_flat, make_work, work_buffers, work_from


@njit
def _write_through(a: np.ndarray, b: np.ndarray) -> float:
    v = borrow(a)
    w = borrow(b)
    v[1] = 7.5
    w[1, 2] = -2.0
    return v[0] + w[0, 0] + v.shape[0] + w.shape[1] + w.strides[0]


def test_a_borrowed_view_is_the_same_memory():
    a = np.arange(4.0)
    b = np.zeros((3, 4))
    got = _write_through(a, b)
    assert a.tolist() == [0.0, 7.5, 2.0, 3.0]
    assert b[1, 2] == -2.0 and b.sum() == -2.0
    assert got == 0.0 + 0.0 + 4 + 4 + 32  # shape and strides as the array's


@njit
def _junction_stat(fb, ib, lay, k: int) -> int:
    M = from_flat(fb, ib, lay)
    M.jn_stat[0] += k
    M.jn_p[0] = 123.0
    return M.jn_stat[0]


def test_the_models_fields_are_views_into_its_buffers():
    m = cores.make_sim(load_scenario("drop"), 0).model
    before = int(m.jn_stat[0])
    assert _junction_stat(m.fb, m.ib, m.lay, 3) == before + 3
    assert int(m.jn_stat[0]) == before + 3  # the tuple's own view of ib sees it
    assert m.jn_p[0] == 123.0


@njit
def _work_views(wf, wi, nb: int, m: int, nl: int):
    """work_from's views as (address, bytes) each, and copies of the Work's arrays."""
    ws, w, ytry, before, after = work_from(wf, wi, nb, m, nl)
    spans = []
    for a in (ws.meff, ws.g, ws.vr, ws.pa, ws.va, ws.pb, ws.vb, ws.pj, ws.vj, ws.jt, ws.jo,
              ws.f6, ytry, before, after):  # fmt: skip
        spans.append((a.ctypes.data, a.nbytes))
    for a in (ws.F, ws.Mb, ws.E, ws.jq, ws.ju, ws.jm, ws.K6, w):
        spans.append((a.ctypes.data, a.nbytes))
    spans.append((ws.Rs.ctypes.data, ws.Rs.nbytes))
    ints = [(ws.jl.ctypes.data, ws.jl.nbytes), (ws.ja.ctypes.data, ws.ja.nbytes)]
    copies = (ws.F.copy(), ws.Mb.copy(), ws.Rs.copy(), ws.meff.copy(), ws.g.copy(),
              ws.vr.copy(), ws.pa.copy(), ws.va.copy(), ws.pb.copy(), ws.vb.copy(),
              ws.E.copy(), ws.pj.copy(), ws.vj.copy(), ws.jq.copy(), ws.ju.copy(),
              ws.jl.copy(), ws.jt.copy(), ws.ja.copy(), ws.jo.copy(), ws.jm.copy(),
              ws.K6.copy(), ws.f6.copy())  # fmt: skip
    return spans, ints, copies, w.shape, ytry.shape[0], before.shape[0], after.shape[0]


def _disjoint_within(spans, base: int, size: int) -> bool:
    spans = sorted(spans)
    inside = all(base <= a and a + n <= base + size for a, n in spans)
    return inside and all(a + n <= b for (a, n), (b, _) in zip(spans, spans[1:], strict=False))


def test_the_integrations_scratch_is_make_works_arrays_without_overlap():
    """work_from carves every scratch array of an integration call out of the two
    buffers, none overlapping another, the Work zeroed and shaped as make_work makes it."""
    for nb, m, nl in ((1, 19, 0), (5, 66, 6), (3, 45, 4)):
        wf, wi = work_buffers(nb, m, nl)
        wf[:], wi[:] = 9.0, 9  # what a previous call left
        spans, ints, copies, wshape, ny, nbef, naft = _work_views(wf, wi, nb, m, nl)
        assert _disjoint_within(spans, wf.ctypes.data, wf.nbytes), (nb, m, nl)
        assert sum(n for _, n in spans) == wf.nbytes  # the buffer is used whole
        assert _disjoint_within(ints, wi.ctypes.data, wi.nbytes)
        ref = make_work(nb)
        for got, want in zip(copies, ref, strict=True):
            assert got.shape == want.shape and got.dtype == want.dtype
            assert not got.any()  # zeroed, as np.zeros made them
        assert (wshape, ny, nbef, naft) == ((5, m), m, nl, nl)
