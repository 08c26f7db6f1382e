"""CVODE driven from compiled callbacks: no Python inside the integrator's loop.

The same CVODE as ``yaw_drake.engine.cvode`` (scikit-sundae's SUNDIALS 7 libraries, BDF, dense
direct solver, the same options), but its right-hand side and Jacobian are ``numba.cfunc``s
that CVODE calls directly: they read the state from CVODE's vector, fill the spline inputs,
run the model's compiled derivatives (``CompiledOde``'s ``ode_rhs_*``) or its Jacobian tape
and write CVODE's vector or dense matrix. scikit-sundae's Cython loop instead makes two numpy
arrays and a Python call per evaluation, and per step a Python-level copy of the state into a
list it grows 500 rows at a time: measured on the Monte Carlo run (30 s of ``ch5_kick_closed_loop``,
46k steps) that was 2.6 s of 3.6 s per run.

What the callbacks read lives in numpy arrays the integrator keeps alive; CVODE's
``user_data`` is an int64 array of their addresses and sizes (``_UD``). The callbacks of one
compiled model are generated once (a small module beside the compiled code, keyed by the
compiled function's module and name) and cached on disk by numba like the model's code.

Steps are taken one at a time (``CV_ONE_STEP``) from Python: one ctypes call and one row copy
per step (~2 us), the states at every step end as ``CvodeIntegrator`` gives them; with an
output period CVODE interpolates to the grid (``CV_NORMAL``). Held inputs split the run into
segments as there (``CVodeReInit``): both drivers share the segment loop and the grid
(``engine.segments``). A model whose inputs need a Drake port evaluated per
call (``CompiledOde._ports``) or a compiled (not taped) Jacobian is not handled here:
``supported(ode)`` says so and ``yaw_drake.engine.cvode`` keeps scikit-sundae for it.
"""
from __future__ import annotations

import ctypes
import hashlib
import importlib.util
import os
import sys

import numpy as np

from .compiled import cache_dir
from .segments import Progress, integrate_segments
from .sundials import (CV_BDF, CV_NORMAL, CV_ONE_STEP, CV_TSTOP_RETURN, MESSAGES, CvodeRun,
                       IntegrationFailed, as_array, library)
from .tape import Tape

# user_data layout (int64 slots)
(_N, _W, _NW, _P, _NP, _PACK, _NPACK, _NRHS, _NJAC, _CODE, _NCODE, _V, _NV, _FIRST, _XAT,
 _WAT, _PAT, _OUTS, _NOUTS, _PJ, _NPJ, _JV, _NNZ, _ROWS, _COLS, _UD) = range(26)

_TEMPLATE = '''"""CVODE callbacks of {module}.{fname} (yaw_drake.engine.cvode_native)."""
import numba
import numpy as np
from numba import carray

from yaw_drake.engine.ode import _fill_splines
from yaw_drake.engine.sundials import JAC_SIG, RHS_SIG, address_of, data_address, f64_at, i64_at
from yaw_drake.engine.tape import _call
from {module} import {fname} as _f

_opts = dict(cache=True, nogil=True, error_model="numpy")


@numba.cfunc(RHS_SIG, **_opts)
def rhs(t, y, ydot, ud):
    u = carray(i64_at(address_of(ud)), ({nud},))
    n = u[{N}]
    x = carray(f64_at(data_address(y)), (n,))
    out = carray(f64_at(data_address(ydot)), (n,))
    w = carray(f64_at(u[{W}]), (u[{NW}],))
    if u[{NPACK}] > 0:
        _fill_splines(t, w, carray(f64_at(u[{PACK}]), (u[{NPACK}],)))
    _f(t, x, w, carray(f64_at(u[{P}]), (u[{NP}],)), out)
    u[{NRHS}] += 1
    return 0


@numba.cfunc(JAC_SIG, **_opts)
def jac(t, y, fy, J, ud, tmp1, tmp2, tmp3):
    u = carray(i64_at(address_of(ud)), ({nud},))
    n = u[{N}]
    x = carray(f64_at(data_address(y)), (n,))
    w = carray(f64_at(u[{W}]), (u[{NW}],))
    if u[{NPACK}] > 0:
        _fill_splines(t, w, carray(f64_at(u[{PACK}]), (u[{NPACK}],)))
    nnz = u[{NNZ}]
    jv = carray(f64_at(u[{JV}]), (nnz,))
    _call(carray(i64_at(u[{CODE}]), (u[{NCODE}], 4)), carray(f64_at(u[{V}]), (u[{NV}],)),
          u[{FIRST}], t, x, w, carray(f64_at(u[{PJ}]), (u[{NPJ}],)), u[{XAT}], u[{WAT}],
          u[{PAT}], carray(i64_at(u[{OUTS}]), (u[{NOUTS}],)), jv)
    rows = carray(i64_at(u[{ROWS}]), (nnz,))
    cols = carray(i64_at(u[{COLS}]), (nnz,))
    d = carray(f64_at(data_address(J)), (n * n,))
    for k in range(n * n):
        d[k] = 0.0
    for k in range(nnz):
        d[cols[k] * n + rows[k]] = jv[k]          # column-major
    u[{NJAC}] += 1
    return 0

'''


def supported(ode) -> str:
    """'' when this driver can integrate ``ode``, else why not."""
    if ode._ports:
        return "an input is a Drake port evaluated at each call"
    if not isinstance(ode._jac, Tape):
        return "its Jacobian is compiled code, not a tape"
    mod = sys.modules.get(getattr(ode._f, "__module__", ""), None)
    if mod is None or not getattr(mod, "__file__", None):
        return "its derivatives are not a compiled module's function"
    return ""


_CALLBACKS: dict = {}


def callbacks(ode):
    """(rhs, jac) cfuncs for the compiled derivatives of ``ode`` (generated, cached)."""
    module, fname = ode._f.__module__, ode._f.__name__
    key = (module, fname)
    if key in _CALLBACKS:
        return _CALLBACKS[key]
    slots = dict(N=_N, W=_W, NW=_NW, P=_P, NP=_NP, PACK=_PACK, NPACK=_NPACK, NRHS=_NRHS,
                 NJAC=_NJAC, CODE=_CODE, NCODE=_NCODE, V=_V, NV=_NV, FIRST=_FIRST, XAT=_XAT,
                 WAT=_WAT, PAT=_PAT, OUTS=_OUTS, NOUTS=_NOUTS, PJ=_PJ, NPJ=_NPJ, JV=_JV,
                 NNZ=_NNZ, ROWS=_ROWS, COLS=_COLS)
    text = _TEMPLATE.format(module=module, fname=fname, nud=_UD, **slots)
    digest = hashlib.sha1(text.encode()).hexdigest()[:16]
    name = f"yaw_drake_cvode_{digest}"
    mod = sys.modules.get(name)
    if mod is None:
        path = cache_dir() / f"{name}.py"
        if not path.exists():
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(text)
            os.replace(tmp, path)
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod        # before it runs: numba's cache rebuilds the cfuncs'
        try:                           # environment by importing the module by name
            spec.loader.exec_module(mod)
        except BaseException:
            del sys.modules[name]
            raise
    _CALLBACKS[key] = (mod.rhs, mod.jac)
    return _CALLBACKS[key]


class NativeCvode:
    """CVODE on ``ode`` with compiled callbacks; the interface of ``CvodeIntegrator``
    (``integrate`` returns a ``CvodeRun``, raises ``IntegrationFailed``)."""

    def __init__(self, ode, rtol: float, atol, max_step: float = 0.0, jacobian: str = "exact",
                 max_order: int = 5, min_step: float = 1e-12, max_num_steps: int = 100000):
        why = supported(ode)
        if why:
            raise ValueError(f"native CVODE cannot integrate this model: {why}")
        self.ode, self.lib = ode, library()
        self.rtol, self.atol = float(rtol), atol
        self.max_step, self.min_step = float(max_step or 0.0), float(min_step)
        self.jacobian, self.max_order, self.max_num_steps = jacobian, int(max_order), max_num_steps
        self._rhs, self._jac = callbacks(ode)
        tape = ode._jac
        self._keep = {"code": np.ascontiguousarray(tape.code, dtype=np.int64),
                      "outs": np.ascontiguousarray(tape.out_slots, dtype=np.int64),
                      "rows": np.ascontiguousarray(ode.rows, dtype=np.int64),
                      "cols": np.ascontiguousarray(ode.cols, dtype=np.int64)}
        ud = np.zeros(_UD, dtype=np.int64)
        ud[_N] = ode.n
        for (a, n), arr in (((_W, _NW), ode._w), ((_P, _NP), ode._p_rhs),
                            ((_PACK, _NPACK), ode._pack), ((_V, _NV), tape._v),
                            ((_PJ, _NPJ), ode._p_jac), ((_JV, _NNZ), ode._jv),
                            ((_CODE, _NCODE), self._keep["code"]),
                            ((_OUTS, _NOUTS), self._keep["outs"])):
            if arr.dtype not in (np.float64, np.int64) or not arr.flags.c_contiguous:
                raise ValueError("native CVODE: an array it reads is not contiguous float64/int64")
            ud[a], ud[n] = arr.ctypes.data, arr.shape[0]
        if not ode._splines:
            ud[_NPACK] = 0
        ud[_FIRST], ud[_XAT], ud[_WAT], ud[_PAT] = tape.first, tape.x_at, tape.w_at, tape.p_at
        ud[_ROWS], ud[_COLS] = self._keep["rows"].ctypes.data, self._keep["cols"].ctypes.data
        self._ud = ud
        self._mem = None
        self._setup()

    # ---- CVODE's objects ----------------------------------------------------------------
    def _check(self, flag, what):
        if flag < 0:
            raise RuntimeError(f"CVODE {what}: flag {flag} ({MESSAGES.get(flag, 'error')})")

    def _setup(self):
        lib, n = self.lib, self.ode.n
        self._ctx = ctypes.c_void_p()
        self._check(lib.SUNContext_Create(0, ctypes.byref(self._ctx)), "SUNContext_Create")
        self._y = lib.N_VNew_Serial(n, self._ctx)
        self._ya = as_array(lib.N_VGetArrayPointer(self._y), n)
        self._ya[:] = self.ode.x0
        self._mem = ctypes.c_void_p(lib.CVodeCreate(CV_BDF, self._ctx))
        mem = self._mem
        self._check(lib.CVodeInit(mem, self._rhs.address, 0.0, self._y), "CVodeInit")
        self._atol_v = None
        if np.ndim(self.atol) == 0:
            self._check(lib.CVodeSStolerances(mem, self.rtol, float(self.atol)), "tolerances")
        else:
            self._atol_v = lib.N_VNew_Serial(n, self._ctx)
            as_array(lib.N_VGetArrayPointer(self._atol_v), n)[:] = np.asarray(self.atol, float)
            self._check(lib.CVodeSVtolerances(mem, self.rtol, self._atol_v), "tolerances")
        self._A = lib.SUNDenseMatrix(n, n, self._ctx)
        self._LS = lib.SUNLinSol_Dense(self._y, self._A, self._ctx)
        self._check(lib.CVodeSetLinearSolver(mem, self._LS, self._A), "SetLinearSolver")
        if self.jacobian == "exact":
            self._check(lib.CVodeSetJacFn(mem, self._jac.address), "SetJacFn")
        self._check(lib.CVodeSetUserData(mem, self._ud.ctypes.data), "SetUserData")
        # the options scikit-sundae sets (its defaults: 3 Newton iterations, 10 convergence
        # failures, CVODE's own first step)
        self._check(lib.CVodeSetMaxNonlinIters(mem, 3), "SetMaxNonlinIters")
        self._check(lib.CVodeSetMaxConvFails(mem, 10), "SetMaxConvFails")
        self._check(lib.CVodeSetInitStep(mem, 0.0), "SetInitStep")
        self._check(lib.CVodeSetMinStep(mem, self.min_step), "SetMinStep")
        self._check(lib.CVodeSetMaxStep(mem, self.max_step), "SetMaxStep")
        self._check(lib.CVodeSetMaxOrd(mem, self.max_order), "SetMaxOrd")
        self._check(lib.CVodeSetMaxNumSteps(mem, self.max_num_steps), "SetMaxNumSteps")

    def close(self):
        lib = self.lib
        if self._mem is not None:
            lib.CVodeFree(ctypes.byref(self._mem))
            lib.SUNLinSolFree(self._LS)
            lib.SUNMatDestroy(self._A)
            lib.N_VDestroy(self._y)
            if self._atol_v is not None:
                lib.N_VDestroy(self._atol_v)
            lib.SUNContext_Free(ctypes.byref(self._ctx))
            self._mem = None

    def __del__(self):
        try:
            self.close()
        except Exception:       # noqa: BLE001 - interpreter shutdown
            pass

    # ---- integration ----------------------------------------------------------------------
    def integrate(self, t0: float, t1: float, x0, progress: bool = False,
                  output_period: float = 0.0):
        """As ``CvodeIntegrator.integrate``: the same segments and grid (``engine.segments``)."""
        ode, lib, mem, ya, y = self.ode, self.lib, self._mem, self._ya, self._y
        rhs0, jac0 = self._ud[_NRHS], self._ud[_NJAC]
        tret = ctypes.c_double()
        cvode, by_t = lib.CVode, ctypes.byref(tret)
        report = Progress(t0, t1, progress).at

        def solve(ta, tb, x, outs, samples):
            ya[:] = x
            self._check(lib.CVodeReInit(mem, ta, y), "ReInit")
            self._check(lib.CVodeSetStopTime(mem, tb), "SetStopTime")
            j = 0
            while True:
                if outs is None:
                    flag = cvode(mem, tb, y, by_t, CV_ONE_STEP)
                else:
                    flag = cvode(mem, outs[j], y, by_t, CV_NORMAL)
                    j += 1
                if flag < 0:
                    raise IntegrationFailed(tret.value, ya.copy(), f"{MESSAGES.get(flag, 'error')} "
                                            f"(flag {flag})")
                samples.append(tret.value, ya)
                report(tret.value)
                if flag == CV_TSTOP_RETURN or tret.value >= tb or (outs is not None and
                                                                  j >= len(outs)):
                    break
        t, X, steps, segments = integrate_segments(ode, t0, t1, x0, output_period, solve)
        lib.CVodeClearStopTime(mem)
        nrhs = int(self._ud[_NRHS] - rhs0)
        njac = int(self._ud[_NJAC] - jac0)
        ode.evaluations += nrhs
        ode.jacobian_evaluations += njac
        return CvodeRun(t, X, steps, nrhs, njac, segments)
