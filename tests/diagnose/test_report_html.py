"""The one-page report (``diagnose/html_report.py``): the verdict sentences on hand-made
reports (a location named only where it is claimed, the set otherwise), the augmented
scenario's comment for every effect of the library, and report.html of a real diagnosis
(self-contained, the verdict, the candidates, the plots), looked at in headless Chromium."""
import base64
import html
import re
import types

import numpy as np
import pytest

from yaw_drake.diagnose import effects as E, html_report as H, report
from yaw_drake.errors import InputError
from yaw_drake.model import measured
from yaw_drake.model.config import load_scenario, scenario_from_yaml, scenario_text
from yaw_drake.plots import replay
from yaw_drake.runtime import outputs

from .diagnose_helpers import hide_at

PHRASES = {(eff, loc): words for eff, locs in H.LOCATION_WORDS.items()
           for loc, words in locs.items()}


def places_named(text, effect):
    """The locations of ``effect`` whose words appear in ``text``."""
    return {loc for (eff, loc), words in PHRASES.items() if eff == effect and words in text}


def friction(loc, claimed, lset, amb=None, static=12.1, iv=(10.4, 13.6), conf=0.95):
    key = f"joint_friction@{loc}"
    return {"name": "joint_friction", "key": key,
            "parameters": {"static_N": static, "ratio": 1.2, "location": loc},
            "baseline_parameters": {"static_N": 2.66, "ratio": 1.2},
            "interval_95": {"static_N": list(iv), "size": [7.7, 10.9]},
            "probability": conf, "confidence": conf,
            "location_confidence": 0.97 if claimed else 0.55, "location_claimed": claimed,
            "location_set": [f"joint_friction@{x}" for x in lset],
            "ambiguity_set": sorted(amb or [f"joint_friction@{x}" for x in lset])}


def named(*effects, **extra):
    rep = {"verdict": "named", "missing_effects": list(effects), "partial_effects": [],
           "gap_before": 0.069, "gap_after": 0.0015, "noise_floor": 0.0041,
           "gap_reduction": 0.978, "unexplained_where": []}
    rep.update(extra)
    return rep


def test_every_effect_and_location_has_words():
    for name, spec in E.EFFECTS.items():
        assert name in H.EFFECT_WORDS
        if spec.locations != ("",):
            assert set(spec.locations) == set(H.LOCATION_WORDS[name]), name
        assert set(H.SCENARIO_KEYS[name]) == {p.key for p in spec.params}, name
    # no place's words inside another's, so a text tells which places it names
    ws = list(PHRASES.values())
    assert not [a for a in ws for b in ws if a != b and a in b]


def test_a_claimed_location_is_named_with_its_size_and_interval():
    e = friction("pedal", True, ["pedal"], amb=["joint_friction@pedal", "cable_stretch"])
    rep = named(e, next_test={"maneuver": "rudder_doublet", "separates":
                              ["joint_friction@pedal", "cable_stretch"]})
    s = H.effect_sentence(rep, e)
    assert s.startswith("Friction at the pedal pivot: static friction referred to the pedal "
                        "12.1 N [10.4, 13.6] (95 %)")
    assert "the baseline model has 2.66 N there" in s and "probability 95 %" in s
    assert "cannot be told from Cable runs softer than nominal (cable_stretch)" in s
    assert "run the rudder_doublet maneuver next" in s
    assert places_named(s, "joint_friction") == {"pedal"}


@pytest.mark.parametrize("lset", [["pedal", "summing"], ["summing", "pedal", "aft_cable"],
                                  ["pedal", "forward_cable", "aft_cable", "summing"],
                                  ["summing"]])
def test_an_unclaimed_location_names_the_set_never_one_joint(lset):
    e = friction(lset[0], False, lset)
    post = {"models": [{"label": f"joint_friction@{x}", "keys": [f"joint_friction@{x}"],
                        "probability": 0.9 / len(lset)} for x in lset]}
    rep = named(e, posterior=post, next_test={"scenario_file": "next_test.yaml",
                                              "kind": "designed", "separates":
                                              [f"joint_friction@{x}" for x in lset]})
    s = H.verdict_sentence(rep)
    found = places_named(s, "joint_friction")
    assert len(found) != 1, s
    assert found <= set(lset), s
    if len(lset) > 1:
        assert found == set(lset), s          # each member named, with its share
        assert "run the designed test next_test.yaml (designed) next" in s
    assert "joint_friction@" not in s and "there)" not in s
    assert "12.1 N [10.4, 13.6] (95 %)" in s


def test_a_contiguous_set_reads_as_a_stretch_of_the_load_path():
    w = H.place_words("joint_friction", ["summing", "pedal", "aft_cable", "forward_cable"])
    assert w == ("at one of the 4 connections from the pedal pivot to the torque-tube pivot "
                 "(summing lever)")
    assert H.place_words("rod_end_backlash", ["input", "front"]) == (
        "in one of the front rod end (pedal to forward quadrant) or the input rod end (torque "
        "tube to PCU input link)")


def test_a_clearance_is_shown_in_mm_and_an_effect_without_place_has_none():
    e = {"name": "rod_end_backlash", "key": "rod_end_backlash@front",
         "parameters": {"clearance_m": 8.1e-4, "location": "front"},
         "interval_95": {"clearance_m": [7.0e-4, 9.4e-4]}, "location_claimed": True,
         "location_confidence": 0.96, "probability": 0.9, "ambiguity_set": []}
    s = H.effect_sentence(named(e), e)
    assert "in the front rod end" in s and "diametric clearance 0.81 mm [0.7, 0.94] (95 %)" in s
    d = {"name": "valve_deadband", "key": "valve_deadband", "parameters": {"overlap_m": 6e-5},
         "baseline_parameters": {"overlap_m": 1.27e-5}, "interval_95": {"overlap_m": [5e-5, 7e-5]},
         "probability": 0.8, "ambiguity_set": ["valve_deadband"]}
    s = H.effect_sentence(named(d), d)
    assert s.startswith("Control-valve dead band") and "0.06 mm [0.05, 0.07]" in s
    assert "(the baseline model has 0.0127 mm)" in s and "location" not in s


def test_none_and_unexplained_get_their_own_sentences():
    none = {"verdict": "none", "missing_effects": [], "partial_effects": [],
            "gap_before": 0.0030, "gap_after": 0.0030, "noise_floor": 0.0107,
            "nuisance": {"assumed": 0.03, "source": "stated"},
            "posterior": {"p_none": 0.91, "models": []}}
    s = H.verdict_sentence(none)
    assert s.startswith("Nothing to add to the model") and "0.3 % of the signals' span" in s
    assert "+-3 %" in s and "probability 91 % that nothing is missing" in s
    part = friction("summing", False, ["summing", "pedal"])
    unexpl = {"verdict": "unexplained", "missing_effects": [], "partial_effects": [part],
              "gap_before": 0.05, "gap_after": 0.02, "noise_floor": 0.004,
              "unexplained_where": [{"channel": "rudder_deg", "t0_s": 1.2, "t1_s": 2.4,
                                     "regime": ["near zero velocity"]}]}
    ss = H.verdict_sentences(unexpl)
    assert ss[0].startswith("A residual remains that no effect of the library explains: "
                            "rudder (deg) 1.20-2.40 s (near zero velocity)")
    assert ss[1].startswith("Part of it: Friction at one of the pedal pivot or the torque-tube")
    assert places_named(" ".join(ss), "joint_friction") == {"pedal", "summing"}


def test_the_page_of_a_hand_made_report_escapes_its_text_and_stands_alone(tmp_path):
    rep = named(friction("pedal", True, ["pedal"]),
                candidates=[{"name": "joint_friction", "location": "pedal",
                             "key": "joint_friction@pedal", "round": 1, "fitted": True,
                             "size": 9.4, "gap_after": 0.0015}],
                data_quality={"gaps": [{"channel": "rudder_deg", "t0_s": 1.0, "t1_s": 1.1,
                                        "samples": 20, "kind": "dropout", "file": "r.csv"}],
                              "masked_share": {"rudder_deg": 0.033}, "rates_hz": {
                                  "rudder_deg": 200.0}, "notes": ["<script>alert(1)</script>"]},
                files=[{"file": "r<1>.csv", "maneuver": "pedal_release", "samples": 601,
                        "channels": ["rudder_deg"]}])
    text = H.page(rep, tmp_path)
    assert "<script" not in text and "&lt;script&gt;alert(1)&lt;/script&gt;" in text
    assert "r&lt;1&gt;.csv" in text and "http" not in text
    # no posterior: the candidates without a probability column, their gap removed
    assert "<th>round</th>" in text and "<th>probability</th>" not in text
    assert "98 %" in text and "3.3 %" in text and "dropout" in text
    assert html.escape(H.verdict_sentences(rep)[0]) in text


def test_a_users_report_html_is_not_overwritten(tmp_path):
    (tmp_path / "report.html").write_text("<p>mine</p>")
    with pytest.raises(InputError, match="report.html"):
        report.check_out(tmp_path, ["rec.csv"])
    assert (tmp_path / "report.html").read_text() == "<p>mine</p>"


@pytest.mark.parametrize("maneuver", ["pedal_release", "rudder_doublet"])
def test_the_scenario_comment_maps_every_reported_parameter_to_its_keys(maneuver):
    name = measured.maneuver_scenario(maneuver)
    sc = load_scenario(name)
    drive = types.SimpleNamespace(overrides=[])
    for eff, loc in E.candidate_keys(sc):
        spec = E.EFFECTS[eff]
        placed = E.at_size(sc, eff, loc, spec.reference_size)
        sets = placed.overrides(sc)
        sc_aug = scenario_from_yaml(scenario_text(name, sets), name)
        entry = {"name": eff, "key": placed.key, "parameters": placed.parameters()}
        text = H.scenario_comment({"verdict": "named"}, sc_aug, drive,
                                  [("missing_effects[0]", entry, sets)], "rec.csv")
        assert all(ln.startswith("# ") for ln in text.splitlines())
        assert f"sets {spec.path(loc)}" in text
        for p in spec.params:
            value = placed.value(p.key)
            assert f"(report: missing_effects[0].parameters.{p.key})" in text
            # the value the comment gives is the reported one, read from the scenario's keys
            shown = re.search(rf"= ([-0-9.e+]+)[^\n]*\(report: missing_effects\[0\]"
                              rf"\.parameters\.{p.key}\)", text)
            assert float(shown.group(1)) == pytest.approx(value, rel=1e-5), (eff, p.key, text)
        if loc:
            assert f"location = {loc}: the key {spec.path(loc)}" in text


# ------------------------------------------------------------------ a real diagnosis
@pytest.fixture(scope="module")
def diagnosed(tmp_path_factory):
    """Friction hidden at the summing lever in a pedal release (5x its detection threshold),
    diagnosed in this process, written to ``out``."""
    from yaw_drake.diagnose.synth import synth
    from yaw_drake.diagnose.workflow import Options, run_diagnosis
    tmp = tmp_path_factory.mktemp("report_html")
    hide, _ = hide_at("pedal_release", "joint_friction@summing", 5.0)
    path, _ = synth("pedal_release", tmp / "rec.csv", hides=[hide], seed=11)
    out = tmp / "out"
    result = run_diagnosis([path], out=out, options=Options(workers=0, progress=False))
    return result.report, out


@pytest.mark.slow      # a diagnosis (seconds when its runs are memoized, minutes cold)
def test_report_html_stands_alone_with_the_verdict_candidates_and_plots(diagnosed):
    rep, out = diagnosed
    page = out / "report.html"
    assert page.is_file() and outputs.is_ours(page)
    assert rep["outputs"]["report_html"] == str(page)
    text = page.read_text(encoding="utf-8")
    assert len(text.encode()) < H.MAX_BYTES
    assert not re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", text, re.I)
    assert "http://" not in text and "https://" not in text and "<script" not in text
    assert "@import" not in text and "url(" not in text
    assert rep["verdict"] == "named"
    e = rep["missing_effects"][0]
    first = H.verdict_sentences(rep)[0]
    assert html.escape(first) in text
    size = f"{H.num(e['parameters']['static_N'])} N [{H.num(e['interval_95']['static_N'][0])}, "
    assert size in first
    if not e["location_claimed"]:
        assert len(places_named(first, "joint_friction")) != 1
    # the candidates with their probabilities, the chart, the data quality
    assert "<th>probability</th>" in text and "<svg" in text
    for m in sorted(rep["posterior"]["models"], key=lambda m: -m["probability"])[:3]:
        assert f"<td>{html.escape(m['label'])}</td>" in text
    assert "Data quality" in text and "pedal force (N)" in text
    imgs = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)
    assert len(imgs) == 2          # traces and residuals of the one record
    assert all(base64.b64decode(b)[:8] == b"\x89PNG\r\n\x1a\n" for b in imgs)


@pytest.mark.slow
def test_the_augmented_scenario_says_what_was_added_and_its_keys(diagnosed):
    rep, out = diagnosed
    text = (out / "augmented_scenario.yaml").read_text()
    head = [ln for ln in text.splitlines() if ln.startswith("#")]
    e = rep["missing_effects"][0]
    loc = e["parameters"]["location"]
    comment = "\n".join(head)
    assert f"- joint_friction at {loc} (missing_effects[0];" in comment
    assert f"static_N = friction.{loc}.preload x friction.{loc}.mu_static" in comment
    assert "(report: missing_effects[0].parameters.static_N)" in comment
    sc = load_scenario(str(out / "augmented_scenario.yaml"))
    f = getattr(sc.friction, loc)
    assert f.preload * f.mu_static == pytest.approx(e["parameters"]["static_N"], rel=1e-9)
    assert f"= {f.preload * f.mu_static:.6g} N" in comment


@pytest.mark.slow
@pytest.mark.skipif(not replay.browser(),
                    reason="chromium is not installed: the Makefile's set-up installs Debian's "
                           "chromium with apt; here apt could not (no network or no root)")
def test_chromium_draws_the_page(diagnosed, tmp_path):
    _, out = diagnosed
    png = replay.screenshot(out / "report.html", tmp_path / "page.png", size=(1000, 2400),
                            at_s=0.2)
    import matplotlib.pyplot as plt
    rgb = plt.imread(png)[..., :3]
    assert rgb.shape[:2] == (2400, 1000)
    ink = rgb.min(axis=-1) < 0.8
    assert ink.mean() > 0.03, ink.mean()
    # drawn down the page: text at the top, the plots below it
    rows = ink.any(axis=1)
    assert rows[:300].mean() > 0.2 and rows[1200:2400].mean() > 0.5
    # the verdict's box: its blue rule at the left of the first lines
    blue = (np.abs(rgb - np.array([0x2b, 0x5f, 0xad]) / 255.0).max(axis=-1) < 0.08)
    assert blue[:400].sum() > 500
