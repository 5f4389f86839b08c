"""numpy's own BLAS, called from compiled kernels: a dot product and a matrix-vector
product with numpy's bits on any machine.

numpy hands `a @ b` of two float64 vectors to OpenBLAS's ddot and `A @ x` of a C-ordered
matrix to its dgemv; OpenBLAS picks its kernels by the CPU, and their summation order (fused
multiply-adds or not, which terms first) differs between CPUs. A compiled kernel that
sums in an order of its own therefore matches numpy only where the orders agree
(tests/unit/_fma_premise.py). These call the very library numpy calls, the OpenBLAS its
wheel carries (numpy.libs/libscipy_openblas64_*.so, 64-bit integers, `scipy_` prefixed
names), with the arguments numpy passes:

- `dot(n, x, y)`: numpy's 1-D `x @ y` (its dot loop: `0.0 + cblas_ddot(n, x, 1, y, 1)`,
  so a -0.0 sum comes out +0.0 as numpy's does);
- `gemv(A, x, y)`: numpy's `A @ x` of a C-ordered (m, n) matrix into y (its matmul:
  `cblas_dgemv(ColMajor, Trans, n, m, 1.0, A, n, x, 1, 0.0, y, 1)`; a single row, m = 1,
  with its dot loop, as numpy does);
- `gemm(A, B, C, b_transposed)`: numpy's `A @ B` (or `A @ B.T`) of C-ordered matrices,
  every dimension above 1, into C (its matmul:
  `cblas_dgemm(RowMajor, NoTrans, NoTrans or Trans, m, p, n, 1.0, A, n, B, ldb, 0.0, C, p)`;
  numpy takes A @ A.T with syrk instead, so B must not be A when transposed);
- `outer(a, b, C)`: numpy's `a[:, None] @ b[None, :]` and a column times a 1x1 matrix
  (a core dimension of 1: no BLAS, its plain loop, `0.0 + a[i] * b[j]`).

The symbols are registered with LLVM by name (llvmlite's add_symbol), so the kernels that
call them stay in numba's on-disk cache; the registration happens when this module is
imported, before any kernel that calls them is compiled or loaded. With compilation off
(EDL_NO_JIT=1) the same names are plain numpy. tests/unit/test_blas.py holds both to numpy's
`@` bit for bit.
"""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np

from edl_core.jit import JIT_ENABLED, njit

_DDOT = "scipy_cblas_ddot64_"
_DGEMV = "scipy_cblas_dgemv64_"
_DGEMM = "scipy_cblas_dgemm64_"
_ROW_MAJOR, _COL_MAJOR, _NO_TRANS, _TRANS = 101, 102, 111, 112  # CBLAS_ORDER, _TRANSPOSE


class BlasMissingError(RuntimeError):
    """numpy's bundled OpenBLAS is not where numpy's PyPI wheel puts it."""


def openblas_path() -> Path:
    """The OpenBLAS shared library of numpy's wheel."""
    libs = Path(np.__file__).resolve().parent.parent / "numpy.libs"
    found = sorted(libs.glob("libscipy_openblas64_*.so*"))
    if not found:
        raise BlasMissingError(
            f"numpy's OpenBLAS (libscipy_openblas64_*.so) is not in {libs}: the compiled "
            "kernels call numpy's own BLAS and need numpy's PyPI wheel (requirements.txt "
            "pins it); EDL_NO_JIT=1 runs without compiling"
        )
    return found[0]


if JIT_ENABLED:
    import llvmlite.binding as _llvm
    from numba import types as _t
    from numba.extending import intrinsic as _intrinsic

    _lib = ctypes.CDLL(str(openblas_path()))
    for _name in (_DDOT, _DGEMV, _DGEMM):
        _llvm.add_symbol(_name, ctypes.cast(getattr(_lib, _name), ctypes.c_void_p).value)

    _P = _t.CPointer(_t.float64)
    _ddot = _t.ExternalFunction(_DDOT, _t.float64(_t.int64, _P, _t.int64, _P, _t.int64))
    _dgemv = _t.ExternalFunction(
        _DGEMV,
        _t.void(
            _t.int32, _t.int32, _t.int64, _t.int64, _t.float64, _P, _t.int64, _P, _t.int64,
            _t.float64, _P, _t.int64,
        ),
    )  # fmt: skip
    _dgemm = _t.ExternalFunction(
        _DGEMM,
        _t.void(
            _t.int32, _t.int32, _t.int32, _t.int64, _t.int64, _t.int64, _t.float64, _P,
            _t.int64, _P, _t.int64, _t.float64, _P, _t.int64,
        ),
    )  # fmt: skip

    @_intrinsic
    def _ptr(typingctx, arr):
        """The data pointer of a float64 array."""
        sig = _P(arr)

        def codegen(context, builder, signature, args):
            return context.make_array(signature.args[0])(context, builder, args[0]).data

        return sig, codegen

    @njit
    def dot(n: int, x: np.ndarray, y: np.ndarray) -> float:
        """numpy's x @ y of two contiguous float64 vectors of length n."""
        return 0.0 + _ddot(n, _ptr(x), 1, _ptr(y), 1)

    @njit
    def gemv(A: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
        """numpy's A @ x of a C-ordered float64 (m, n) matrix and an n-vector, into y."""
        m, n = A.shape
        if m == 1:  # numpy takes a single row with its dot loop
            y[0] = 0.0 + _ddot(n, _ptr(A), 1, _ptr(x), 1)
            return
        _dgemv(_COL_MAJOR, _TRANS, n, m, 1.0, _ptr(A), n, _ptr(x), 1, 0.0, _ptr(y), 1)

    @njit
    def gemm(A: np.ndarray, B: np.ndarray, C: np.ndarray, b_transposed: bool) -> None:
        """numpy's A @ B (B.T if b_transposed) of C-ordered float64 matrices, into C."""
        m, n = A.shape
        p = B.shape[0] if b_transposed else B.shape[1]
        tb = _TRANS if b_transposed else _NO_TRANS
        ldb = n if b_transposed else p
        _dgemm(_ROW_MAJOR, _NO_TRANS, tb, m, p, n, 1.0, _ptr(A), n, _ptr(B), ldb, 0.0, _ptr(C), p)

else:

    def dot(n: int, x: np.ndarray, y: np.ndarray) -> float:
        """numpy's x @ y (compilation off: numpy itself)."""
        return float(x[:n] @ y[:n])

    def gemv(A: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
        """numpy's A @ x into y (compilation off: numpy itself)."""
        y[:] = A @ x

    def gemm(A: np.ndarray, B: np.ndarray, C: np.ndarray, b_transposed: bool) -> None:
        """numpy's A @ B (B.T if b_transposed) into C (compilation off: numpy itself)."""
        C[:] = A @ (B.T if b_transposed else B)


@njit
def outer(a: np.ndarray, b: np.ndarray, C: np.ndarray) -> None:
    """numpy's product of a column and a row (a core dimension of 1), into C: its plain
    loop, each element 0.0 + a[i] * b[j]."""
    for i in range(a.shape[0]):
        for j in range(b.shape[0]):
            C[i, j] = 0.0 + a[i] * b[j]
