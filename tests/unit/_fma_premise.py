"""The premise of the compiled kernels that reproduce numpy's small products bit for bit
(fsw_node/entry_kernel.py, radar_node/beam_kernel.py): numpy's R.T @ H, R.T @ v and a @ b
of 3-vectors on this machine are fma(a2, b2, fma(a1, b1, a0 * b0)). It holds for
OpenBLAS's kernels on the x86-64 machines the kernels were written on. It does not
on an AMD EPYC seen on 2026-12-17 (numpy 2.4.6, OpenBLAS 0.3.31, its Haswell core): there
numpy's small products are not fused. Where it fails the bit-for-bit tests are undefined:
`bitwise` skips them with this named, while each kernel's tolerance test still runs (its
bound set by the conditioning, measured on that AMD machine). A run is still the same on
the bench and in process on any machine: both call the same kernels."""

from __future__ import annotations

import numpy as np
import pytest

from edl_core.jit import fma


def _blas_is_fma_left_to_right() -> bool:
    rng = np.random.default_rng(11)
    for _ in range(300):
        R, H, v = rng.standard_normal((3, 3)), rng.standard_normal((3, 3)), rng.standard_normal(3)
        M = R.T @ H
        for i in range(3):
            if float(v @ R[:, i]) != fma(v[2], R[2, i], fma(v[1], R[1, i], v[0] * R[0, i])):
                return False
            for j in range(3):
                if M[i, j] != fma(R[2, i], H[2, j], fma(R[1, i], H[1, j], R[0, i] * H[0, j])):
                    return False
    return True


BLAS_FMA = _blas_is_fma_left_to_right()
bitwise = pytest.mark.skipif(
    not BLAS_FMA, reason="numpy's BLAS here does not sum 3-term products as fma chains"
)
