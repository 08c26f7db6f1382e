"""Python systems that the garbage collector can free when their run ends.

Without the two measures here, every Python ``LeafSystem`` of a run stays alive forever after
``gc.collect()``, and with it the run's whole ``Diagram`` (its systems and their builder are
tied together by pydrake's reference cycles, ``_pydrake_internal_ref_cycle_peers``). Measured
on ``ch5_kick_closed_loop``: one Diagram and 52 leaf systems left a run, ~3.7 MB of resident
memory a run (docs/performance.md, "Memory per run"). There are two independent causes, both
outside this project's code (pydrake 1.51 on CPython 3.11). Either one alone keeps the systems
alive:

1. **The instance ``__dict__`` visited twice.** pydrake's classes keep their instance attributes
   in a CPython-managed dict (``Py_TPFLAGS_MANAGED_DICT``, ``__dictoffset__ == 0``). A Python
   subclass without ``__slots__`` is given a dict slot of its own (``__dictoffset__ == -80``).
   The collector then visits the same dict from CPython's ``subtype_traverse`` and again from
   pybind11's ``tp_traverse`` (``gc.get_referents(system)`` lists it twice). Its count of
   references from outside becomes -1, which reads as "referenced from outside", so the dict
   and everything reachable from it (ports, builder, Diagram) is never freed. The same class
   with ``__slots__ = ()`` is freed. Every class in the chain needs it: one subclass without it
   brings the second slot back. ``SystemMeta`` gives it to every class it makes.
2. **Callbacks held from C++.** ``DeclareVectorOutputPort`` / ``DeclareAbstractOutputPort``
   keep their Python callback in a C++ ``std::function``. A callback that references the
   system (a bound method, or a closure over ``self``) closes the cycle system -> C++ system ->
   callback -> system, and the collector cannot see the C++ link (Drake issues #22515, #23930,
   #24162; fixed upstream for vector output ports only, after this version). ``weak_callback``
   gives Drake a callback that holds its system weakly. While the system can be evaluated, its
   Diagram, builder or Simulator keeps it alive.

``tests/model/test_run_memory.py`` counts the Diagrams and Blocks left after repeated runs.
"""
from __future__ import annotations

import weakref

from pydrake.systems.framework import LeafSystem


class SystemMeta(type(LeafSystem)):
    """The metaclass of this project's Python systems: every class it makes gets
    ``__slots__ = ()`` unless the class declares slots of its own. Instances still take any
    attribute: the attributes go into the pydrake base's managed dict (cause 1 above)."""

    def __new__(mcls, name, bases, namespace, **kwargs):
        namespace.setdefault("__slots__", ())
        return super().__new__(mcls, name, bases, namespace, **kwargs)


def weak_callback(system, function, *bound):
    """``function(system, *bound, *args)`` as a callable that holds ``system`` only weakly, for
    the callbacks Drake keeps in C++ (cause 2 above)."""
    ref = weakref.ref(system)
    name = f"{type(system).__name__}.{getattr(function, '__name__', 'callback')}"

    def callback(*args):
        owner = ref()
        if owner is None:
            raise RuntimeError(f"{name}: the system this callback belongs to no longer exists")
        return function(owner, *bound, *args)
    return callback
