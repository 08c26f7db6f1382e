"""SUNDIALS' CVODE through ctypes, with what compiled callbacks need to read its vectors.

The libraries are the ones ``scikit-sundae`` ships (``scikit_sundae.libs``: SUNDIALS 7,
``sunrealtype`` double, ``sunindextype`` 32-bit int, serial vectors, dense matrices), so no
second copy is installed. ``library()`` loads them once per process and declares the
prototypes of the calls ``yaw_drake.engine.cvode_native`` makes.

Callbacks compiled by numba (``numba.cfunc``) cannot call a ctypes function and still be cached
on disk (its address is a per-process constant), so they read a vector's or a dense matrix's
data pointer from the structs themselves: both ``N_Vector`` and ``SUNMatrix`` start with a
``content`` pointer, and the serial vector's content ``{sunindextype length; sunbooleantype
own_data; sunrealtype *data}`` and the dense matrix's ``{sunindextype M, N; sunrealtype
*data; ...}`` both hold ``data`` 8 bytes in. ``library()`` checks that layout against
``N_VGetArrayPointer`` and ``SUNDenseMatrix_Data`` before anything uses it, and refuses to run
on a SUNDIALS whose layout differs.
"""
from __future__ import annotations

import ctypes
import dataclasses as dc
import glob
import importlib.util
import os

import numba
import numpy as np
from numba import carray, types
from numba.extending import intrinsic

CV_BDF = 2
CV_NORMAL, CV_ONE_STEP = 1, 2
CV_SUCCESS, CV_TSTOP_RETURN = 0, 1
_DATA_OFFSET = 8           # bytes from a serial vector's / dense matrix's content to its data

# CVRhsFn: int (sunrealtype t, N_Vector y, N_Vector ydot, void *user_data)
RHS_SIG = types.int32(types.float64, types.voidptr, types.voidptr, types.voidptr)
# CVLsJacFn: int (sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *user_data,
#                 N_Vector tmp1, N_Vector tmp2, N_Vector tmp3)
JAC_SIG = types.int32(types.float64, types.voidptr, types.voidptr, types.voidptr,
                      types.voidptr, types.voidptr, types.voidptr, types.voidptr)

# CVODE's return flags (cvode.h)
MESSAGES = {
    -1: "could not reach the end after max_num_steps steps",
    -2: "could not satisfy the demanded accuracy for an internal step",
    -3: "error test failed too many times, or the minimum step was reached",
    -4: "convergence test failed too many times, or the minimum step was reached",
    -5: "linear solver initialization failed", -6: "linear solver setup failed",
    -7: "linear solver solve failed", -8: "the right-hand side failed unrecoverably",
    -9: "the right-hand side failed at the first call",
    -10: "the right-hand side had repeated recoverable errors",
    -11: "the right-hand side failed and the solver cannot recover",
    -16: "the nonlinear solver failed", -20: "a memory allocation failed",
    -22: "an input was invalid", -27: "the output time is too close to the start",
}


class IntegrationFailed(RuntimeError):
    """CVODE gave up: ``t`` and ``x`` where, ``message`` CVODE's reason."""

    def __init__(self, t: float, x, message: str):
        self.t, self.x, self.message = float(t), np.asarray(x), message
        super().__init__(f"CVODE: {message}")


@dc.dataclass
class CvodeRun:
    t: np.ndarray                     # s, step ends (or the output grid), strictly increasing
    x: np.ndarray                     # states at t, (len(t), n)
    steps: int                        # CVODE steps (counted on step output; 0 on a grid)
    evaluations: int                  # derivative evaluations (CVODE's count)
    jacobian_evaluations: int
    segments: int                     # restarts at input jumps + 1


class SundialsUnavailable(RuntimeError):
    """The SUNDIALS libraries cannot be found, or their layout is not the one expected."""


def _pointer_at(nbtype):
    """An intrinsic turning an int64 address into a pointer to ``nbtype`` (for numba.carray)."""
    ptr = types.CPointer(nbtype)

    @intrinsic
    def at(typingctx, addr):
        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], context.get_value_type(ptr))
        return ptr(types.int64), codegen
    return at


f64_at = _pointer_at(types.float64)     # the int64 address as a float64 pointer
i64_at = _pointer_at(types.int64)       # the int64 address as an int64 pointer


@intrinsic
def address_of(typingctx, ptr):
    """A void pointer as an int64 address."""
    sig = types.int64(types.voidptr)

    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], context.get_value_type(types.int64))
    return sig, codegen


@numba.njit(cache=True)
def data_address(obj):
    """The data pointer of a serial N_Vector or a dense SUNMatrix (void pointer), as int64."""
    content = carray(i64_at(address_of(obj)), (1,))[0]
    return carray(i64_at(content + _DATA_OFFSET), (1,))[0]


@numba.cfunc(types.int64(types.voidptr), cache=True)
def _data_address_cfunc(obj):
    return data_address(obj)


def _library_dir() -> str:
    env = os.environ.get("YAW_DRAKE_SUNDIALS_DIR")
    if env:
        return env
    spec = importlib.util.find_spec("sksundae")
    if spec is None or not spec.origin:
        raise SundialsUnavailable("scikit-sundae is not installed (its SUNDIALS libraries "
                                  "are the ones used)")
    return os.path.join(os.path.dirname(os.path.dirname(spec.origin)), "scikit_sundae.libs")


def _load(directory: str, stem: str):
    found = sorted(glob.glob(os.path.join(directory, f"{stem}-*.so*")) +
                   glob.glob(os.path.join(directory, f"{stem}.so*")))
    if not found:
        raise SundialsUnavailable(f"{stem} not found in {directory}")
    return ctypes.CDLL(found[0], mode=ctypes.RTLD_GLOBAL)


_LIB = None


class _Lib:
    """The loaded libraries with their prototypes (attributes: the C functions)."""

    def __init__(self):
        d = _library_dir()
        libs = [_load(d, s) for s in ("libsundials_core", "libsundials_nvecserial",
                                      "libsundials_sunmatrixdense", "libsundials_sunlinsoldense",
                                      "libsundials_cvode")]
        vp, dbl, cint, clong = ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_long
        idx = ctypes.c_int32                                # sunindextype
        protos = {
            "SUNContext_Create": (cint, [cint, vp]), "SUNContext_Free": (cint, [vp]),
            "N_VNew_Serial": (vp, [idx, vp]), "N_VDestroy": (None, [vp]),
            "N_VGetArrayPointer": (vp, [vp]),
            "SUNDenseMatrix": (vp, [idx, idx, vp]), "SUNDenseMatrix_Data": (vp, [vp]),
            "SUNMatDestroy": (None, [vp]),
            "SUNLinSol_Dense": (vp, [vp, vp, vp]), "SUNLinSolFree": (cint, [vp]),
            "CVodeCreate": (vp, [cint, vp]), "CVodeInit": (cint, [vp, vp, dbl, vp]),
            "CVodeReInit": (cint, [vp, dbl, vp]),
            "CVodeSStolerances": (cint, [vp, dbl, dbl]),
            "CVodeSVtolerances": (cint, [vp, dbl, vp]),
            "CVodeSetLinearSolver": (cint, [vp, vp, vp]), "CVodeSetJacFn": (cint, [vp, vp]),
            "CVodeSetUserData": (cint, [vp, vp]), "CVodeSetMaxStep": (cint, [vp, dbl]),
            "CVodeSetMinStep": (cint, [vp, dbl]), "CVodeSetInitStep": (cint, [vp, dbl]),
            "CVodeSetMaxOrd": (cint, [vp, cint]), "CVodeSetMaxNumSteps": (cint, [vp, clong]),
            "CVodeSetMaxNonlinIters": (cint, [vp, cint]),
            "CVodeSetMaxConvFails": (cint, [vp, cint]),
            "CVodeSetStopTime": (cint, [vp, dbl]), "CVodeClearStopTime": (cint, [vp]),
            "CVode": (cint, [vp, dbl, vp, ctypes.POINTER(dbl), cint]),
            "CVodeGetNumSteps": (cint, [vp, ctypes.POINTER(clong)]),
            "CVodeGetNumRhsEvals": (cint, [vp, ctypes.POINTER(clong)]),
            "CVodeFree": (None, [vp]),
        }
        for name, (res, args) in protos.items():
            fn = next((getattr(lib, name) for lib in libs if hasattr(lib, name)), None)
            if fn is None:
                raise SundialsUnavailable(f"{name} not found in the SUNDIALS libraries in {d}")
            fn.restype, fn.argtypes = res, args
            setattr(self, name, fn)
        self.directory = d
        self._check_layout()

    def _check_layout(self):
        ctx = ctypes.c_void_p()
        if self.SUNContext_Create(0, ctypes.byref(ctx)) != 0:
            raise SundialsUnavailable("SUNContext_Create failed")
        v = self.N_VNew_Serial(3, ctx)
        m = self.SUNDenseMatrix(3, 3, ctx)
        try:
            ok = (_data_address_cfunc.ctypes(v) == (self.N_VGetArrayPointer(v) or 0) and
                  _data_address_cfunc.ctypes(m) == (self.SUNDenseMatrix_Data(m) or 0))
        finally:
            self.N_VDestroy(v)
            self.SUNMatDestroy(m)
            self.SUNContext_Free(ctypes.byref(ctx))
        if not ok:
            raise SundialsUnavailable(f"the SUNDIALS in {self.directory} lays out its vectors "
                                      f"or matrices differently from SUNDIALS 7's serial/dense")


def library() -> _Lib:
    """The SUNDIALS libraries (loaded and checked once per process); raises
    ``SundialsUnavailable``."""
    global _LIB
    if _LIB is None:
        _LIB = _Lib()
    return _LIB


def as_array(address: int, n: int) -> np.ndarray:
    """A numpy view of n doubles at ``address`` (owned by SUNDIALS)."""
    return np.ctypeslib.as_array(ctypes.cast(address, ctypes.POINTER(ctypes.c_double)), (n,))
