"""numpy's own BLAS and LAPACK, called from compiled kernels: dot, matrix-vector and
matrix products and the solve of a small system, with numpy's bits on any machine.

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
- `gemm_tn(A, B, C)`: numpy's `A.T @ B` of C-ordered (k, m) and (k, p) matrices, every
  dimension above 1 (A.T is Fortran-ordered to numpy's matmul:
  `cblas_dgemm(RowMajor, Trans, NoTrans, m, p, k, 1.0, A, m, B, p, 0.0, C, p)`);
- `vecmat(x, A, y)`: numpy's `x @ A` of a vector and a C-ordered (n, p) matrix, p > 1, into
  y (its matmul: `cblas_dgemv(RowMajor, Trans, p, n, 1.0, A, p, x, 1, 0.0, y, 1)`);
- `gesv(A, B)`: numpy.linalg's solve of A X = B (B of one or more columns, C-ordered)
  into B, A overwritten: its `_umath_linalg` gufuncs copy both into Fortran order and call
  LAPACK's dgesv; returns dgesv's info (numpy raises LinAlgError("Singular matrix") when
  it is not 0, and its solve and inv are `gesv` of b and of the identity);
- `pow(x, y)`: Python's `x ** y` of two floats, which is the C library's pow (glibc's is
  not x * x for y = 2 in about 1 case in 1000; LLVM would make a pow it recognises of 2.0
  into x * x, so this one is registered under a name of its own);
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
_DGESV = "scipy_dgesv_64_"  # LAPACK (Fortran calling convention: every argument a pointer)
_POW = "edl_libm_pow"  # the C library's pow, under a name LLVM does not simplify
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


def _libm_pow():
    """The pow this interpreter's float ** calls: the C library's, as the process has it
    (the interpreter's own symbols first; the C math library by name otherwise)."""
    try:
        return ctypes.CDLL(None).pow
    except AttributeError:
        from ctypes.util import find_library

        return ctypes.CDLL(find_library("m")).pow


if JIT_ENABLED:
    import llvmlite.binding as _llvm
    from numba import types as _t
    from numba.extending import intrinsic as _intrinsic

    _lib = ctypes.CDLL(str(openblas_path()))
    for _name in (_DDOT, _DGEMV, _DGEMM, _DGESV):
        _llvm.add_symbol(_name, ctypes.cast(getattr(_lib, _name), ctypes.c_void_p).value)
    _llvm.add_symbol(_POW, ctypes.cast(_libm_pow(), ctypes.c_void_p).value)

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

    _pow = _t.ExternalFunction(_POW, _t.float64(_t.float64, _t.float64))
    _PI = _t.CPointer(_t.int64)
    _dgesv = _t.ExternalFunction(_DGESV, _t.void(_PI, _PI, _P, _PI, _PI, _P, _PI, _PI))

    @_intrinsic
    def _ptr(typingctx, arr):
        """The data pointer of a contiguous array."""
        sig = _t.CPointer(arr.dtype)(arr)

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
    def pow(x: float, y: float) -> float:  # noqa: A001 - Python's x ** y, by name
        """Python's x ** y of two floats (the C library's pow)."""
        return _pow(x, y)

    @njit
    def vecmat(x: np.ndarray, A: np.ndarray, y: np.ndarray) -> None:
        """numpy's x @ A of an n-vector and a C-ordered float64 (n, p) matrix, into y."""
        n, p = A.shape
        _dgemv(_ROW_MAJOR, _TRANS, n, p, 1.0, _ptr(A), p, _ptr(x), 1, 0.0, _ptr(y), 1)

    @njit
    def gesv(A: np.ndarray, B: np.ndarray) -> int:
        """numpy.linalg's solve of A X = B into B (C-ordered, (n,) or (n, k)); A is
        overwritten. Returns LAPACK's info (0: solved)."""
        n = A.shape[0]
        k = 1 if B.ndim == 1 else B.shape[1]
        a = np.empty(n * n)  # Fortran order, as numpy's linearize copies
        b = np.empty(n * k)
        for i in range(n):
            for j in range(n):
                a[j * n + i] = A.flat[i * n + j]
            for j in range(k):
                b[j * n + i] = B.flat[i * k + j]
        iv = np.empty(n + 5, dtype=np.int64)  # ipiv, then n, nrhs, lda, ldb, info
        iv[n], iv[n + 1], iv[n + 2], iv[n + 3], iv[n + 4] = n, k, n, n, 0
        _dgesv(
            _ptr(iv[n:]), _ptr(iv[n + 1 :]), _ptr(a), _ptr(iv[n + 2 :]), _ptr(iv),
            _ptr(b), _ptr(iv[n + 3 :]), _ptr(iv[n + 4 :]),
        )  # fmt: skip
        for i in range(n):
            for j in range(k):
                B.flat[i * k + j] = b[j * n + i]
        return iv[n + 4]

    @njit
    def gemm_tn(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> None:
        """numpy's A.T @ B of C-ordered float64 (k, m) and (k, p) matrices, every dimension
        above 1 and B not A, into C (its matmul reads A.T as Fortran-ordered: Trans)."""
        k, m = A.shape
        p = B.shape[1]
        _dgemm(_ROW_MAJOR, _TRANS, _NO_TRANS, m, p, k, 1.0, _ptr(A), m, _ptr(B), p, 0.0, _ptr(C), p)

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

    def pow(x: float, y: float) -> float:  # noqa: A001 - Python's x ** y, by name
        """Python's x ** y (compilation off: itself)."""
        return x**y

    def gemm_tn(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> None:
        """numpy's A.T @ B into C (compilation off: numpy itself)."""
        C[:] = A.T @ B

    def vecmat(x: np.ndarray, A: np.ndarray, y: np.ndarray) -> None:
        """numpy's x @ A into y (compilation off: numpy itself)."""
        y[:] = x @ A

    def gesv(A: np.ndarray, B: np.ndarray) -> int:
        """numpy.linalg's solve into B (compilation off: numpy's own solve; 1 where it
        raises LinAlgError)."""
        try:
            X = np.linalg.solve(A, B)
        except np.linalg.LinAlgError:
            return 1
        B[...] = X
        return 0


@njit
def outer(a: np.ndarray, b: np.ndarray, C: np.ndarray) -> None:
    """numpy's product of a column and a row (a core dimension of 1), into C: its plain
    loop, each element 0.0 + a[i] * b[j]."""
    for i in range(a.shape[0]):
        for j in range(b.shape[0]):
            C[i, j] = 0.0 + a[i] * b[j]


@njit
def inv(A: np.ndarray, out: np.ndarray) -> int:
    """numpy.linalg.inv(A) of a float64 (n, n) matrix into `out` (C-ordered): numpy's
    call, LAPACK's dgesv of A against the identity. A is left as it is. Returns LAPACK's
    info (not 0: A singular, where numpy raises LinAlgError("Singular matrix"))."""
    n = A.shape[0]
    for i in range(n):
        for j in range(n):
            out[i, j] = 1.0 if i == j else 0.0
    return gesv(A.copy(), out)
