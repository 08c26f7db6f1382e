"""The diagnosis demonstration's line in the `yaw-drake run` table (the run itself takes
minutes: not run here; ``diagnose.demo`` runs the same workflow the other tests check)."""
from yaw_drake.app.main_run import table

from ..studies.test_main_run import fake_summary


def test_table_has_the_demo_line_hidden_named_and_the_gap():
    s = fake_summary()
    s["diagnosis_demo"] = {
        "hidden": [{"name": "rod_end_backlash",
                    "parameters": {"clearance_m": 1.0e-3, "location": "front"}}],
        "named": [{"name": "rod_end_backlash",
                   "parameters": {"clearance_m": 9.6e-4, "location": "front"}}],
        "verdict": "named", "gap_before": 0.31, "gap_after": 0.021}
    s["files"]["diagnosis_demo"] = ["out/diagnosis_demo/report.json",
                                    "out/diagnosis_demo/traces_rec.png"]
    text = table(s)
    flat = " ".join(line.strip() for line in text.splitlines())
    assert "hidden rod_end_backlash (clearance_m 0.001, location front)" in flat
    assert "named rod_end_backlash (clearance_m 0.00096, location front) (named)" in flat
    assert "gap 0.31 -> 0.021" in flat and "traces_rec.png" in flat
    lines = text.splitlines()
    assert len(lines) <= 45 and max(map(len, lines)) <= 100
    assert "diagnosis demo" not in table(fake_summary())
