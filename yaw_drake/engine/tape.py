"""Straight-line code run by one compiled interpreter instead of being compiled itself.

The writers of ``yaw_drake.engine.compiled`` and ``yaw_drake.engine.jacobian`` emit Python
source of a restricted form: ``name = expression`` lines over ``t``, ``x[i]``, ``w[i]``,
``p[i]``, float literals, ``+ - * / **``, comparisons, ``& | not``, ``math.<f>``, ``abs``,
``min``, ``max`` and ``_sel(c, a, b)``, then ``out[i] = name``. numba compiles such code at
about 1-4 ms per statement (its type inference and lowering, measured: 58 s for the 2,800
lines of the closed loop's Jacobian on this loaded machine, once per model structure), which
is worth paying for the derivatives (called ~10^4-10^5 times a run) but not for functions
called a few hundred times (the Jacobian, the logged signals).

``Tape(source, params)`` parses that source (``ast``) into instructions over a slot array
and ``run_tape`` (numba, compiled once for every model) executes them: the same arithmetic
in the same order, so the same results to the last bit but for the libm calls, at ~5-10 ns
per instruction. ``Tape`` is called like the compiled function: ``tape(t, x, w, p, out)``.
"""
from __future__ import annotations

import ast
import math

import numba
import numpy as np

# op codes (the interpreter tests them in this order: the frequent ones first)
(MUL, ADD, SUB, DIV, SEL, MAX, MIN, NEG, POW, ABS, GT, GE, LT, LE, EQ, NE, AND, OR, NOT,
 EXP, LOG, SQRT, TANH, SIN, COS, TAN, ASIN, ACOS, ATAN, SINH, COSH, ATAN2, CEIL, FLOOR,
 COPY) = range(35)
_BIN = {ast.Mult: MUL, ast.Add: ADD, ast.Sub: SUB, ast.Div: DIV, ast.Pow: POW,
        ast.BitAnd: AND, ast.BitOr: OR}
_CMP = {ast.Gt: GT, ast.GtE: GE, ast.Lt: LT, ast.LtE: LE, ast.Eq: EQ, ast.NotEq: NE}
_CALL = {"abs": ABS, "min": MIN, "max": MAX, "_sel": SEL, "math.exp": EXP, "math.log": LOG,
         "math.sqrt": SQRT, "math.tanh": TANH, "math.sin": SIN, "math.cos": COS,
         "math.tan": TAN, "math.asin": ASIN, "math.acos": ACOS, "math.atan": ATAN,
         "math.sinh": SINH, "math.cosh": COSH, "math.atan2": ATAN2, "math.ceil": CEIL,
         "math.floor": FLOOR}


@numba.njit(cache=True, error_model="numpy", nogil=True)
def run_tape(code, v, first):
    """Execute ``code`` (rows: op, a, b, c) on the slot array ``v``; row i writes slot
    first + i."""
    for i in range(code.shape[0]):
        op, a, b, c = code[i, 0], code[i, 1], code[i, 2], code[i, 3]
        if op == MUL:
            r = v[a] * v[b]
        elif op == ADD:
            r = v[a] + v[b]
        elif op == SUB:
            r = v[a] - v[b]
        elif op == DIV:
            r = v[a] / v[b]
        elif op == SEL:
            r = v[b] if v[a] != 0.0 else v[c]
        elif op == MAX:
            r = max(v[a], v[b])
        elif op == MIN:
            r = min(v[a], v[b])
        elif op == NEG:
            r = -v[a]
        elif op == POW:
            r = v[a] ** v[b]
        elif op == ABS:
            r = abs(v[a])
        elif op == GT:
            r = 1.0 if v[a] > v[b] else 0.0
        elif op == GE:
            r = 1.0 if v[a] >= v[b] else 0.0
        elif op == LT:
            r = 1.0 if v[a] < v[b] else 0.0
        elif op == LE:
            r = 1.0 if v[a] <= v[b] else 0.0
        elif op == EQ:
            r = 1.0 if v[a] == v[b] else 0.0
        elif op == NE:
            r = 1.0 if v[a] != v[b] else 0.0
        elif op == AND:
            r = 1.0 if (v[a] != 0.0 and v[b] != 0.0) else 0.0
        elif op == OR:
            r = 1.0 if (v[a] != 0.0 or v[b] != 0.0) else 0.0
        elif op == NOT:
            r = 1.0 if v[a] == 0.0 else 0.0
        elif op == EXP:
            r = math.exp(v[a])
        elif op == LOG:
            r = math.log(v[a])
        elif op == SQRT:
            r = math.sqrt(v[a])
        elif op == TANH:
            r = math.tanh(v[a])
        elif op == SIN:
            r = math.sin(v[a])
        elif op == COS:
            r = math.cos(v[a])
        elif op == TAN:
            r = math.tan(v[a])
        elif op == ASIN:
            r = math.asin(v[a])
        elif op == ACOS:
            r = math.acos(v[a])
        elif op == ATAN:
            r = math.atan(v[a])
        elif op == SINH:
            r = math.sinh(v[a])
        elif op == COSH:
            r = math.cosh(v[a])
        elif op == ATAN2:
            r = math.atan2(v[a], v[b])
        elif op == CEIL:
            r = math.ceil(v[a])
        elif op == FLOOR:
            r = math.floor(v[a])
        else:
            r = v[a]
        v[first + i] = r


@numba.njit(cache=True, nogil=True)
def _call(code, v, first, t, x, w, p, x_at, w_at, p_at, out_slots, out):
    v[0] = t
    for i in range(x.shape[0]):
        v[x_at + i] = x[i]
    for i in range(w.shape[0]):
        v[w_at + i] = w[i]
    for i in range(p.shape[0]):
        v[p_at + i] = p[i]
    run_tape(code, v, first)
    for k in range(out_slots.shape[0]):
        out[k] = v[out_slots[k]]


# Parsed tapes by (source, sizes), per process: a study's runs of one model structure write
# the same source (the constants are parameters), so each is parsed once. The instructions
# are shared (read-only); every Tape has its own slot array (threads of a Dask worker).
_PARSED: dict = {}
_PARSED_MAX = 16


class Tape:
    """The function ``def f(t, x, w, p, out)`` of ``source`` (see the module doc) as a tape.

    ``nx``, ``nw``, ``np_``: sizes of x, w and p (the slots they are copied into)."""

    def __init__(self, source: str, nx: int, nw: int, np_: int):
        key = (source, nx, nw, np_)
        parsed = _PARSED.get(key)
        if parsed is None:
            self._parse(source, nx, nw, np_)
            _PARSED[key] = (self.name, self.first, self.code, self.out_slots,
                            self._v[:self.first].copy())
            if len(_PARSED) > _PARSED_MAX:
                _PARSED.pop(next(iter(_PARSED)))
        else:                    # the same code again (a model differing in values only)
            self.name, self.first, self.code, self.out_slots, init = parsed
            self._v = np.zeros(self.first + len(self.code))   # this tape's own slots
            self._v[:self.first] = init
        self.x_at, self.w_at, self.p_at = 1, 1 + nx, 1 + nx + nw
        self.instructions = len(self.code)

    def _parse(self, source: str, nx: int, nw: int, np_: int):
        self.x_at, self.w_at, self.p_at = 1, 1 + nx, 1 + nx + nw
        self._slots = {}                        # source name -> slot
        self._consts = {}                       # literal value -> slot
        self._init = [0.0] * (1 + nx + nw + np_)
        self._code = []
        outs = {}
        fn = ast.parse(source).body[0]
        self.name = fn.name
        for st in fn.body:
            if isinstance(st, ast.Pass):
                continue
            if not (isinstance(st, ast.Assign) and len(st.targets) == 1):
                raise ValueError(f"tape: unexpected statement {ast.unparse(st)}")
            tgt = st.targets[0]
            slot = self._expr(st.value)
            if isinstance(tgt, ast.Name):
                self._slots[tgt.id] = slot
            elif isinstance(tgt, ast.Subscript) and tgt.value.id == "out":
                outs[self._index(tgt)] = slot
            else:
                raise ValueError(f"tape: unexpected target {ast.unparse(tgt)}")
        self.first = len(self._init)
        fix = np.vectorize(lambda s: self.first - s - 1 if s < 0 else s, otypes=[np.int64])
        code = np.array(self._code, dtype=np.int64).reshape(-1, 4)
        if len(code):
            code[:, 1:] = fix(code[:, 1:])
        self.code = code
        self.out_slots = np.array([outs[k] for k in range(len(outs))], dtype=np.int64)
        if len(self.out_slots):
            self.out_slots = fix(self.out_slots)
        self._v = np.zeros(self.first + len(self.code))
        self._v[:self.first] = self._init

    @staticmethod
    def _index(node) -> int:
        return int(ast.literal_eval(node.slice))

    def _const(self, c: float) -> int:
        if c not in self._consts:
            self._consts[c] = len(self._init)
            self._init.append(float(c))
        return self._consts[c]

    def _emit(self, op, a, b=0, c=0) -> int:
        self._code.append((op, a, b, c))
        return -len(self._code)        # instruction i's slot is -(i + 1) until the end

    def _expr(self, e) -> int:
        if isinstance(e, ast.Constant):
            return self._const(float(e.value))
        if isinstance(e, ast.Name):
            if e.id == "t":
                return 0
            if e.id in ("True", "False"):
                return self._const(1.0 if e.id == "True" else 0.0)
            return self._slots[e.id]
        if isinstance(e, ast.Subscript):
            base = {"x": self.x_at, "w": self.w_at, "p": self.p_at}[e.value.id]
            return base + self._index(e)
        if isinstance(e, ast.BinOp):
            return self._emit(_BIN[type(e.op)], self._expr(e.left), self._expr(e.right))
        if isinstance(e, ast.UnaryOp):
            op = {ast.USub: NEG, ast.Not: NOT}[type(e.op)]
            if op == NEG and isinstance(e.operand, ast.Constant):
                return self._const(-float(e.operand.value))
            return self._emit(op, self._expr(e.operand))
        if isinstance(e, ast.Compare) and len(e.ops) == 1:
            return self._emit(_CMP[type(e.ops[0])], self._expr(e.left),
                              self._expr(e.comparators[0]))
        if isinstance(e, ast.Call):
            name = ast.unparse(e.func)
            args = [self._expr(a) for a in e.args] + [0, 0]
            return self._emit(_CALL[name], *args[:3])
        raise ValueError(f"tape: unexpected expression {ast.unparse(e)}")

    def __call__(self, t, x, w, p, out):
        _call(self.code, self._v, self.first, float(t), x, w, p, self.x_at, self.w_at,
              self.p_at, self.out_slots, out)

    def many(self, T, X, W, p, n_out: int) -> np.ndarray:
        """The function at every row: (len(T), n_out) for times T, states X, inputs W."""
        out = np.zeros((len(T), n_out))
        _call_many(self.code, self._v, self.first, np.asarray(T, dtype=float),
                   np.ascontiguousarray(X, dtype=float), np.ascontiguousarray(W, dtype=float),
                   p, self.x_at, self.w_at, self.p_at, self.out_slots, out)
        return out


@numba.njit(cache=True, nogil=True)
def _call_many(code, v, first, T, X, W, p, x_at, w_at, p_at, out_slots, out):
    for k in range(T.shape[0]):
        _call(code, v, first, T[k], X[k], W[k], p, x_at, w_at, p_at, out_slots, out[k])
