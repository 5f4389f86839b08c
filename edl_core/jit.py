"""One switch for numba compilation of the cores' compiled kernels (the truth's hot path,
the flight software's navigation kernels).

Set EDL_NO_JIT=1 (or NUMBA_DISABLE_JIT=1) to run the same functions as plain
Python/numpy (the benchmark's baseline). numba is imported only here, and only when
compiling is on: it is the compiler, not a model dependency.

`fma(a, b, c)` is a * b + c rounded once (IEEE fused multiply-add), for kernels that must
reproduce numpy's small matrix products bit for bit: numpy hands 3x3 products and dot
products to OpenBLAS, whose kernels on the machines they were written on accumulate with
fused multiply-adds, left to right (tests/unit/test_entry_kernel.py holds the two equal
there). On a CPU where they do not (an AMD EPYC: tests/unit/_fma_premise.py), kernel
and numpy form differ by round-off, and the bench and in process still agree. The
compiled form is LLVM's llvm.fma (the hardware instruction, or an exact software
fallback); the plain form is exact rational arithmetic.

numba's on-disk cache notices edits to a function's own file, not to the compiled
functions it calls in other modules; keying the cache folder on the content of every
project source file that holds compiled code makes a stale kernel impossible.
"""

from __future__ import annotations

import hashlib
import math
import os
from fractions import Fraction
from pathlib import Path

import numpy as np

_ROOT = Path(__file__).resolve().parent.parent
_PACKAGES = ("sim_node", "fsw_node", "radar_node", "edl_core")
_DISABLED = os.environ.get("EDL_NO_JIT", "") not in ("", "0")
JIT_ENABLED = not _DISABLED and os.environ.get("NUMBA_DISABLE_JIT", "") in ("", "0")


def _cache_dir() -> str:
    h = hashlib.sha1()
    for pkg in _PACKAGES:
        for f in sorted((_ROOT / pkg).glob("*.py")):
            b = f.read_bytes()
            if b"@njit" in b:  # only the modules that hold compiled code
                h.update(f"{pkg}/{f.name}".encode())
                h.update(b)
    return str(_ROOT / "build" / "numba-cache" / h.hexdigest()[:16])


def cache_dir() -> str:
    """The folder numba caches the kernels in: NUMBA_CACHE_DIR if set, else
    build/numba-cache/<key of the compiled modules' sources>."""
    return os.environ.get("NUMBA_CACHE_DIR") or _cache_dir()


if _DISABLED:

    def njit(*args, **kwargs):
        if args and callable(args[0]):
            return args[0]
        return lambda f: f

    def fma(a: float, b: float, c: float) -> float:
        """a * b + c with one rounding (exact rationals; NaN and infinities as a * b + c)."""
        if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
            return a * b + c
        return float(Fraction(a) * Fraction(b) + Fraction(c))

    def borrow(arr):
        return arr

else:
    os.environ.setdefault("NUMBA_CACHE_DIR", _cache_dir())
    from numba import njit as _nb_njit

    def njit(*args, **kwargs):
        kwargs.setdefault("cache", True)
        kwargs.setdefault("fastmath", False)
        if args and callable(args[0]):
            return _nb_njit(**kwargs)(args[0])
        return _nb_njit(*args, **kwargs)

    from numba import types as _nb_types
    from numba.extending import intrinsic as _nb_intrinsic

    @_nb_intrinsic
    def _llvm_fma(typingctx, a, b, c):
        sig = _nb_types.float64(_nb_types.float64, _nb_types.float64, _nb_types.float64)

        def codegen(context, builder, signature, args):
            return builder.fma(*args)

        return sig, codegen

    @njit
    def fma(a: float, b: float, c: float) -> float:
        """a * b + c with one rounding (llvm.fma)."""
        return _llvm_fma(float(a), float(b), float(c))

    @_nb_intrinsic
    def borrow(typingctx, arr):
        """arr as a view with no owner: compiled code counts no references on it or on the
        views made from it. Only for an array its caller keeps alive for the whole call
        (an argument from Python), never returned or kept."""

        def codegen(context, builder, sig, args):
            src = context.make_array(sig.args[0])(context, builder, value=args[0])
            dst = context.make_array(sig.return_type)(context, builder)
            context.populate_array(
                dst, data=src.data, shape=src.shape, strides=src.strides,
                itemsize=src.itemsize, meminfo=None, parent=None,
            )  # fmt: skip
            return dst._getvalue()

        return arr(arr), codegen


@njit
def dot3(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float) -> float:
    """numpy's dot product of two 3-vectors as OpenBLAS forms it: fused multiply-adds, left
    to right (the premise tests/unit/_fma_premise.py checks)."""
    return fma(a2, b2, fma(a1, b1, a0 * b0))


@njit
def dcm_of(q):
    """edl_core.rotation.dcm_from_quat(q) (body -> reference, q = (x, y, z, w)) for compiled
    kernels: the same float operations in the same order, so the same bits."""
    x, y, z, w = q[0], q[1], q[2], q[3]
    R = np.empty((3, 3))
    R[0, 0], R[0, 1], R[0, 2] = (
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - z * w),
        2.0 * (x * z + y * w),
    )
    R[1, 0], R[1, 1], R[1, 2] = (
        2.0 * (x * y + z * w),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - x * w),
    )
    R[2, 0], R[2, 1], R[2, 2] = (
        2.0 * (x * z - y * w),
        2.0 * (y * z + x * w),
        1.0 - 2.0 * (x * x + y * y),
    )
    return R
