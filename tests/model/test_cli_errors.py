"""The error contract of every subcommand (docs/interfaces.md): bad input exits 2, a failed run
or an unexpected exception exits 1; either way the last line on stderr is the error, one line
naming the file, field or address; with --json stdout is exactly one JSON object; never a
traceback. Argument errors, --version, --set (honoured or refused) and --quiet / --verbose too.

The table runs in process (``cli.main``) for speed; a few rows run the installed console
script, where argparse would otherwise print its usage and exit by itself. The rows with an
unreachable scheduler wait out the connect timeout, so they are slow.
"""
import json
import logging
import subprocess
import sys
from pathlib import Path

import pytest

from yaw_drake import cli
from yaw_drake.errors import InputError, RunError

DEAD = "tcp://127.0.0.1:9"          # the discard port: nothing listens there
BAD_KEY = "feel.breakout_n=3"       # the key is breakout_N
BAD_VALUE = "cables.pretension_N=-5"
slow = pytest.mark.slow


def record(path: Path) -> Path:
    """A small pedal-release record in the measured-data format (20 samples, 4 channels)."""
    rows = [f"{0.05 * i:.2f},{50.0 if i < 10 else 0.0},{0.01 - 4e-4 * i:.4f},"
            f"{0.5 - 0.02 * i:.3f}" for i in range(20)]
    path.write_text("# maneuver: pedal_release\n# flight_case: ground\n"
                    "t_s,pedal_force_N,pedal_pos_m,rudder_deg\n" + "\n".join(rows) + "\n")
    return path


def malformed(path: Path) -> Path:
    path.write_text("# maneuver: pedal_release\nt_s,pedal_force_N,rudder_deg\n0,1,2\n0.1,abc\n")
    return path


# (id, argv with {rec} {bad} {out} placeholders, exit code, what the last stderr line names)
ROWS = [
    ("run-bad-set-key", ["run", "--out", "{out}", "--set", BAD_KEY], 2, "feel.breakout_n"),
    ("validate-bad-set-key", ["validate", "--set", BAD_KEY], 2, "feel.breakout_n"),
    ("validate-bad-set-value", ["validate", "--set", BAD_VALUE], 2, "cables.pretension_N"),
    ("simulate-unknown-scenario", ["simulate", "no_such"], 2, "no scenario 'no_such'"),
    ("simulate-missing-file", ["simulate", "{out}/missing.yaml"], 2, "missing.yaml"),
    ("simulate-bad-set-key", ["simulate", "default", "--set", BAD_KEY], 2, "feel.breakout_n"),
    ("simulate-bad-set-value", ["simulate", "default", "--set", BAD_VALUE], 2,
     "cables.pretension_N"),
    ("simulate-bad-set-syntax", ["simulate", "default", "--set", "no_equals_sign"], 2,
     "--set"),
    ("study-nonexistent", ["study", "no_such", "--out", "{out}"], 2, "'no_such'"),
    ("study-yaw-damper-bad-set-key", ["study", "yaw-damper", "--out", "{out}", "--set", BAD_KEY],
     2, "feel.breakout_n"),
    ("study-yaw-damper-bad-set-value",
     ["study", "yaw-damper", "--out", "{out}", "--set", BAD_VALUE], 2, "cables.pretension_N"),
    ("study-yaw-damper-own-key",
     ["study", "yaw-damper", "--out", "{out}", "--set", "flight_case=cruise"], 2,
     "--set flight_case"),
    ("study-ch5-bad-set-key", ["study", "ch5", "--out", "{out}", "--set", BAD_KEY], 2,
     "feel.breakout_n"),
    ("bench-unknown-case", ["bench", "--case", "no_such"], 2, "no case 'no_such'"),
    ("bench-bad-set-key", ["bench", "--set", BAD_KEY], 2, "feel.breakout_n"),
    ("diagram-unknown-scenario", ["diagram", "--scenario", "no_such", "--out", "{out}"], 2,
     "no scenario 'no_such'"),
    ("diagram-bad-set-value", ["diagram", "--out", "{out}", "--set", BAD_VALUE], 2,
     "cables.pretension_N"),
    ("doe-nonexistent-study", ["doe", "--study", "no_such", "--out", "{out}"], 2,
     "no study 'no_such'"),
    ("doe-bad-set-key", ["doe", "--study", "demo", "--out", "{out}", "--set", BAD_KEY], 2,
     "feel.breakout_n"),
    ("doe-dead-scheduler", ["doe", "--study", "demo", "--out", "{out}", "--scheduler", DEAD], 2,
     DEAD),
    ("synth-unknown-maneuver", ["synth", "--maneuver", "no_such", "-o", "{out}/r.csv"], 2,
     "unknown maneuver 'no_such'"),
    ("synth-unknown-hide", ["synth", "--maneuver", "pedal_release", "--hide", "no_such",
                            "-o", "{out}/r.csv"], 2, "unknown effect 'no_such'"),
    ("synth-bad-hide-value", ["synth", "--maneuver", "pedal_release", "--hide",
                              "rod_end_backlash:clearance_m=-1", "-o", "{out}/r.csv"], 2,
     "clearance_m"),
    ("synth-bad-hide-key", ["synth", "--maneuver", "pedal_release", "--hide",
                            "rod_end_backlash:bogus=1", "-o", "{out}/r.csv"], 2, "bogus"),
    ("synth-bad-set-key", ["synth", "--maneuver", "pedal_release", "--set", BAD_KEY,
                           "-o", "{out}/r.csv"], 2, "feel.breakout_n"),
    ("diagnose-missing-file", ["diagnose", "{out}/missing.csv"], 2, "missing.csv"),
    ("diagnose-malformed-csv", ["diagnose", "{bad}"], 2, "bad.csv: row 4"),
    ("diagnose-bad-set-key", ["diagnose", "{rec}", "--workers", "0", "--set", BAD_KEY], 2,
     "feel.breakout_n"),
    ("diagnose-bad-set-value", ["diagnose", "{rec}", "--workers", "0", "--set", BAD_VALUE], 2,
     "cables.pretension_N"),
    ("diagnose-dead-scheduler", ["diagnose", "{rec}", "--scheduler", DEAD], 2, DEAD),
    ("suite-refuses-set", ["diagnosis-suite", "--out", "{out}", "--set", "feel.breakout_N=30"], 2,
     "diagnosis-suite does not take --set"),
    ("suite-unknown-maneuver", ["diagnosis-suite", "--out", "{out}", "--workers", "0",
                                "--maneuver", "no_such"], 2, "unknown maneuver 'no_such'"),
    ("suite-dead-scheduler", ["diagnosis-suite", "--out", "{out}", "--scheduler", DEAD], 2, DEAD),
    ("calibrate-refuses-set", ["diagnosis-calibrate", "--set", "feel.breakout_N=30"], 2,
     "diagnosis-calibrate does not take --set"),
    ("calibrate-unknown-maneuver", ["diagnosis-calibrate", "--workers", "0", "--records", "1",
                                    "--maneuver", "no_such"], 2, "unknown maneuver 'no_such'"),
    ("calibrate-dead-scheduler", ["diagnosis-calibrate", "--records", "1", "--maneuver",
                                  "pedal_release", "--scheduler", DEAD], 2, DEAD),
    # argument errors: argparse's own checks, reported like any bad input
    ("no-command", [], 2, "COMMAND"),
    ("unknown-command", ["no_such"], 2, "invalid choice: 'no_such'"),
    ("diagnose-no-file", ["diagnose"], 2, "FILE.csv"),
    ("synth-no-output", ["synth", "--maneuver", "pedal_release"], 2, "-o/--output"),
    ("bad-int", ["diagnose", "{rec}", "--workers", "two"], 2, "--workers"),
    ("bad-choice", ["diagnose", "{rec}", "--input", "sideways"], 2, "--input"),
    ("unknown-option", ["simulate", "default", "--workers", "3"], 2, "--workers"),
    ("quiet-and-verbose", ["simulate", "default", "-q", "-v"], 2, "--quiet"),
]
# each row with --json and without; a dead scheduler (a 10 s wait) with --json only
PARAMS = [pytest.param(*row, as_json, id=f"{row[0]}-{'json' if as_json else 'text'}",
                       marks=[slow] if row[0].endswith("dead-scheduler") else [])
          for row in ROWS for as_json in (True, False)
          if as_json or not row[0].endswith("dead-scheduler")]


def _argv(template, tmp_path):
    subs = {"{out}": str(tmp_path / "out"), "{rec}": str(record(tmp_path / "rec.csv")),
            "{bad}": str(malformed(tmp_path / "bad.csv"))}
    out = []
    for a in template:
        for k, v in subs.items():
            a = a.replace(k, v)
        out.append(a)
    return out


def check(code, out, err, want_code, needle, as_json):
    assert code == want_code, (code, out, err)
    assert "Traceback" not in out + err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert lines, "no error line on stderr"
    assert needle in lines[-1], lines[-1]
    if as_json:
        obj = json.loads(out)               # exactly one JSON object: nothing else on stdout
        assert isinstance(obj, dict) and obj["exit_code"] == want_code
        assert obj["error"] == lines[-1]
    else:
        assert out.strip() == ""


@pytest.fixture
def quiet_dask(monkeypatch):
    monkeypatch.setenv("DASK_LOGGING__DISTRIBUTED", "warning")    # main() would set it for good


@pytest.mark.parametrize("name,argv,want,needle,as_json", PARAMS)
def test_bad_input(name, argv, want, needle, as_json, tmp_path, capsys, quiet_dask):
    args = _argv(argv, tmp_path) + (["--json"] if as_json else [])
    code = cli.main(args)
    cap = capsys.readouterr()
    check(code, cap.out, cap.err, want, needle, as_json)


def console(*args, cwd=None):
    """The installed console script beside this interpreter (the one users run)."""
    exe = Path(sys.executable).with_name("yaw-drake")
    p = subprocess.run([str(exe), *args], capture_output=True, text=True, cwd=cwd)
    return p.returncode, p.stdout, p.stderr


@pytest.mark.parametrize("args,needle", [
    (["diagnose", "--json"], "FILE.csv"),
    (["diagnose"], "FILE.csv"),
    (["--json"], "COMMAND"),
    (["synth", "--maneuver", "pedal_release", "--json"], "-o/--output"),
    (["simulate", "no_such", "--json"], "no scenario 'no_such'"),
])
def test_console_script_argument_errors(args, needle):
    code, out, err = console(*args)
    check(code, out, err, 2, needle, "--json" in args)
    if "--json" not in args:
        assert err.startswith("usage: yaw-drake")       # a human gets the usage first


@slow
def test_console_script_dead_scheduler_one_line(tmp_path):
    """Nothing after the error line either (no traceback from a Dask client at exit)."""
    code, out, err = console("diagnose", str(record(tmp_path / "rec.csv")), "--scheduler", DEAD,
                             "--json")
    check(code, out, err, 2, DEAD, True)
    assert len([ln for ln in err.splitlines() if ln.strip()]) == 1, err


def test_version_from_metadata_or_source():
    import yaw_drake
    from importlib import metadata
    code, out, err = console("--version")
    assert code == 0 and out.strip() == f"yaw-drake {metadata.version('yaw_drake')}", err
    assert metadata.version("yaw_drake") == yaw_drake.__version__ == cli.version()


@pytest.mark.parametrize("exc,want,needle", [
    (InputError("pilot.release_time_s", "must be > 0"), 2, "error: pilot.release_time_s"),
    (RunError("integrator gave up at t = 1.2 s"), 1, "run failed: integrator gave up"),
    (ZeroDivisionError("boom\nsecond line"), 1, "internal error: ZeroDivisionError: boom"),
    (KeyboardInterrupt(), 130, "interrupted"),
])
@pytest.mark.parametrize("verbose", [False, True])
def test_every_exception_is_one_line(exc, want, needle, verbose, monkeypatch, capsys):
    def fail(args):
        raise exc
    monkeypatch.setattr(cli, "cmd_simulate", fail)
    code = cli.main(["simulate", "default", "--json"] + (["--verbose"] if verbose else []))
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert code == want and needle in lines[-1] and json.loads(cap.out)["exit_code"] == want
    unexpected = isinstance(exc, ZeroDivisionError)
    assert ("Traceback" in cap.err) == (verbose and unexpected)     # only asked for, only a bug
    if unexpected:
        assert "boom / second line" in lines[-1]                      # one line still


def _subcommands():
    import argparse
    (sub,) = [a for a in cli.parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return sub.choices


@pytest.mark.parametrize("name", sorted(_subcommands()))
def test_every_subcommand_takes_the_common_options(name):
    p = _subcommands()[name]
    opts = {o for a in p._actions for o in a.option_strings}
    assert {"--json", "--set", "--quiet", "--verbose"} <= opts
    (set_action,) = [a for a in p._actions if "--set" in a.option_strings]
    if name in ("diagnosis-suite", "diagnosis-calibrate"):
        assert set_action.help.startswith("refused (exit 2)")


@pytest.mark.parametrize("flag,level", [("--quiet", logging.WARNING), ("--verbose", logging.DEBUG),
                                        (None, logging.INFO)])
def test_quiet_and_verbose_set_the_log_level(flag, level, tmp_path, capsys, quiet_dask):
    code = cli.main(["study", "no_such", "--out", str(tmp_path)] + ([flag] if flag else []))
    capsys.readouterr()
    assert code == 2 and logging.getLogger("yaw_drake").level == level
    dask_level = logging.getLogger("distributed").level
    assert flag == "--verbose" or dask_level == logging.WARNING


def spy_loads(monkeypatch, module) -> list:
    """(name, overrides, scenario) of every ``load_scenario`` call of ``module``, as it goes."""
    seen, real = [], module.load_scenario

    def spy(name, overrides=()):
        sc = real(name, overrides=overrides)
        seen.append((name, tuple(overrides), sc))
        return sc
    monkeypatch.setattr(module, "load_scenario", spy)
    return seen


def stop(*args, **kwargs):
    raise RunError("stopped before the first run")


def study_until_stopped(monkeypatch, capsys, module, stopped: str, argv) -> list:
    """``yaw-drake study ARGV`` with ``module.<stopped>`` raising (exit 1): what it loaded."""
    loads = spy_loads(monkeypatch, module)
    monkeypatch.setattr(module, stopped, stop)
    assert cli.main(["study", *argv, "--json"]) == 1
    assert "stopped" in capsys.readouterr().err
    return loads


def test_study_yaw_damper_applies_set_to_its_scenarios(monkeypatch, tmp_path, capsys):
    from yaw_drake.studies import yaw_damper as yd
    seen = study_until_stopped(monkeypatch, capsys, yd, "build", [
        "yaw-damper", "--out", str(tmp_path / "o"), "--set", "cables.pretension_N=1234"])
    names = [n for n, _, _ in seen]
    assert names == ["rudder_doublet", "sustained_pedal", "rudder_doublet"]   # checked, built
    assert all(sc.cables.pretension_N == 1234.0 for _, _, sc in seen)
    # the study's own keys keep the study's values: the user's come last and touch none of them
    assert seen[-1][1][-1] == "cables.pretension_N=1234"
    assert type(seen[-1][2].yaw_damper).__name__ == "NoYawDamper"       # "off" first

    monkeypatch.setattr(yd, "run", stop)
    with pytest.raises(RunError):
        yd.simulated("cruise", "on", "kick", 10.0, ["cables.pretension_N=1234"])
    sc = seen[-1][2]
    assert sc.cables.pretension_N == 1234.0 and sc.simulation.duration_s == 10.0
    extras = []
    monkeypatch.setattr(yd, "linearized_dutch_roll", lambda c, y, extra=(): extras.append(extra)
                        or {})
    yd.gain_sweep("cruise", factors=(1.0,), sets=["cables.pretension_N=1234"])
    assert extras[0][-1] == "cables.pretension_N=1234"


def test_study_ch5_applies_set_under_each_cases_own(monkeypatch, tmp_path, capsys):
    from yaw_drake.studies import ch5
    loads = study_until_stopped(monkeypatch, capsys, ch5, "run_kick", [
        "ch5", "--out", str(tmp_path / "o"), "--set", "feel.damping_N_s_per_m=300"])
    seen = {(name, ov): sc for name, ov, sc in loads}
    assert len(loads) == len(ch5.CASES) + 1 and len(seen) == len(ch5.CASES)   # all checked first
    damping = {key: sc.feel.damping_N_s_per_m for key, sc in seen.items()}
    user = "feel.damping_N_s_per_m=300"
    assert damping[("ch5_kick", (user,))] == 300.0
    assert damping[("ch5_kick_closed_loop", (user,))] == 300.0
    assert damping[("ch5_kick", (user, "feel.damping_N_s_per_m=0.0"))] == 0.0   # the case's own
