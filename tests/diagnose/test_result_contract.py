"""The report reads a diagnosis through ``DiagnosisResult`` alone: every attribute that
report.py reads of the diagnosis it is given (the parameter ``d`` of its functions) is a field
or a method of the dataclass, none private; the suite reads its result's fields the same way."""
import ast
import dataclasses as dc
import inspect

from yaw_drake.diagnose import report, suite
from yaw_drake.diagnose.result import DiagnosisResult

PUBLIC = {f.name for f in dc.fields(DiagnosisResult)} | {
    n for n, _ in inspect.getmembers(DiagnosisResult) if not n.startswith("_")}


def _reads(module, name):
    """(function, attribute) of every ``name.attribute`` read in functions taking ``name``."""
    tree = ast.parse(inspect.getsource(module))
    out = []
    for fn in ast.walk(tree):
        if isinstance(fn, ast.FunctionDef) and name in [a.arg for a in fn.args.args]:
            out += [(fn.name, node.attr) for node in ast.walk(fn)
                    if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id == name]
    return out


def test_the_report_reads_only_the_result_dataclass():
    reads = _reads(report, "d")
    assert {fn for fn, _ in reads} >= {"build", "write", "_plots", "_named_entry", "_candidates"}
    assert [r for r in reads if r[1] not in PUBLIC] == []


def test_the_suite_reads_only_the_result_dataclass():
    src = inspect.getsource(suite.run_record)
    assert "run_diagnosis(" in src
    reads = [a for fn, a in _reads_of_local(suite.run_record, "res")]
    assert reads and set(reads) <= PUBLIC


def _reads_of_local(fn, name):
    tree = ast.parse(inspect.getsource(fn).lstrip())
    return [(fn.__name__, n.attr) for n in ast.walk(tree) if isinstance(n, ast.Attribute)
            and isinstance(n.value, ast.Name) and n.value.id == name]
