"""The one-page report, ``report.html``, and the words of a diagnosis: the verdict as sentences
an engineer can act on, and the comment of ``augmented_scenario.yaml`` saying what was added
and how its scenario keys map to the reported parameters.

``report.html`` is made of report.json's dict alone (``report.build``, with ``data_quality``,
``posterior``, ``nuisance`` and ``next_test`` where the workflow gives them) and of the plots
already written beside it (their PNG bytes embedded): self-contained (no script, no external
URL, no web font: the system's sans-serif), one page, every text HTML-escaped, its images
scaled down together when they would take it past ``MAX_BYTES``.

Where a named effect's location is not claimed (``location_claimed`` false: the data cannot
tell it with ``posterior.CLAIM``), the sentence names the set of places that together hold its
probability (``location_set``), never one joint of it.
"""
from __future__ import annotations

import base64
import html
import io
import logging
import math
from pathlib import Path

from ..runtime import outputs
from ..units import si_factor
from . import effects as E, posterior
from ..plots.diagnosis import channel_label
from ..model.config import get_field

log = logging.getLogger(__name__)

NAME = "report.html"
MAX_BYTES = 1_500_000        # the page's size limit (images scaled down together past it)
CLAIM = posterior.CLAIM      # location_confidence of a claim, for reports without the flag
                             # made before location_claimed existed

# effect -> what it is, in words (the start of its sentence, before its place)
EFFECT_WORDS = {
    "joint_friction": "Friction",
    "rod_end_backlash": "Clearance",
    "cable_stretch": "Cable runs softer than nominal",
    "valve_deadband": "Control-valve dead band (spool overlap) larger than nominal",
    "valve_friction": "Static friction (a stick state) on the PCU control valve",
    "pcu_support_compliance": "PCU attachment (piston rod to rudder horn) softer than nominal",
}
# effect -> location -> the place, in words; in load-path order, pedal to PCU (docs/model.md,
# docs/chapter5.md's table of the friction locations). Each phrase names one place only and
# none is part of another, so a text can be searched for the places it names.
LOCATION_WORDS = {
    "joint_friction": {"pedal": "the pedal pivot",
                       "forward_cable": "the forward cable quadrant pivot",
                       "aft_cable": "the aft cable quadrant pivot",
                       "summing": "the torque-tube pivot (summing lever)",
                       "input_link": "the PCU input link pivot"},
    "rod_end_backlash": {"front": "the front rod end (pedal to forward quadrant)",
                         "summing": "the summing rod end (aft quadrant to torque tube)",
                         "input": "the input rod end (torque tube to PCU input link)"},
}
PREPOSITION = {"joint_friction": "at", "rod_end_backlash": "in"}
CONNECTIONS = {"joint_friction": "connections", "rod_end_backlash": "rod ends"}
# reported parameter -> the unit it is shown in (SI inside; converted by units.si_factor)
SHOWN_UNIT = {"clearance_m": "mm", "overlap_m": "mm", "stiffness_N_per_m": "MN/m"}


# ---------------------------------------------------------------------------------- words
def place_words(effect: str, locations) -> str:
    """The place of ``effect`` at ``locations`` (one: that place; several: the set, in
    load-path order, as one phrase); '' for an effect with one place."""
    words = LOCATION_WORDS.get(effect)
    locs = [loc for loc in locations if loc]
    if not locs:
        return ""
    if not words:
        return " or ".join(locs)
    order = list(words)
    locs = sorted(set(locs), key=lambda x: order.index(x) if x in order else len(order))
    named = [words.get(loc, loc) for loc in locs]
    prep = PREPOSITION.get(effect, "at")
    if len(named) == 1:
        return f"{prep} {named[0]}"
    idx = [order.index(x) for x in locs if x in order]
    if len(idx) == len(locs) >= 3 and idx == list(range(idx[0], idx[0] + len(idx))):
        return (f"{prep} one of the {len(named)} {CONNECTIONS.get(effect, 'places')} from "
                f"{named[0]} to {named[-1]}")
    return f"{prep} one of {', '.join(named[:-1])} or {named[-1]}"


def key_words(key: str) -> str:
    """A candidate key (``effect@location``, ``none``, ``unexplained``, ``a + b``) in words."""
    if key == "none":
        return "nothing missing: the model as it is"
    if key == "unexplained":
        return "something the library does not hold"
    if " + " in key:
        return "; and ".join(key_words(k.strip()) for k in key.split(" + "))
    eff, loc = E.split_key(key)
    what = EFFECT_WORDS.get(eff, eff)
    where = place_words(eff, [loc])
    return f"{what} {where}".strip()


def shown(param: str, value, unit: str) -> tuple:
    """(number, unit) of a reported SI value in the unit it is shown in (``SHOWN_UNIT``)."""
    to = SHOWN_UNIT.get(param)
    if value is None or not to:
        return value, unit
    factor, _ = si_factor(to, unit.replace("_per_", "/"), f"report parameter {param}")
    return value / factor, to


def num(v) -> str:
    if v is None or not isinstance(v, (int, float)) or not math.isfinite(v):
        return "?"
    return f"{v:.3g}"


def pct(v, digits=2) -> str:
    """A fraction as a percentage (``digits`` significant figures)."""
    if v is None or not math.isfinite(v):
        return "?"
    if 0.0 < abs(v) < 1e-3:
        return "< 0.1 %" if v > 0 else "> -0.1 %"
    return f"{100.0 * v:.{digits}g} %"


def is_claimed(entry: dict) -> bool:
    """Whether the report claims the entry's location (``location_claimed``; for a report
    without it, a location confidence of at least ``CLAIM`` and no other place of the kind in
    its ambiguity set)."""
    if entry.get("location_claimed") is not None:
        return bool(entry["location_claimed"])
    conf = entry.get("location_confidence")
    same = [k for k in entry.get("ambiguity_set", [entry.get("key", "")])
            if E.split_key(k)[0] == entry.get("name")]
    return conf is not None and conf >= CLAIM and len(set(same) | {entry.get("key")}) == 1


def location_set(entry: dict) -> list:
    """The locations of the entry's kind it may be at: ``location_set`` (else the ambiguity
    set's keys of its kind), the named one included."""
    keys = entry.get("location_set") or entry.get("ambiguity_set") or [entry.get("key", "")]
    locs = [E.split_key(k)[1] for k in keys if E.split_key(k)[0] == entry.get("name")]
    loc = entry.get("parameters", {}).get("location", "")
    return list(dict.fromkeys(locs + ([loc] if loc and loc not in locs else [])))


def _size_words(entry: dict, claimed: bool = True) -> str:
    eff = E.EFFECTS.get(entry.get("name"))
    if eff is None:
        return ""
    prim = eff.primary()
    param = next(p for p in eff.params if p.key == prim)
    val, unit = shown(prim, entry.get("parameters", {}).get(prim), param.unit)
    lo, hi = (entry.get("interval_95") or {}).get(prim) or (None, None)
    lo, _ = shown(prim, lo, param.unit)
    hi, _ = shown(prim, hi, param.unit)
    unit = "" if unit == "-" else f" {unit}"
    iv = f" [{num(lo)}, {num(hi)}] (95 %)" if lo is not None and hi is not None else ""
    base = (entry.get("baseline_parameters") or {}).get(prim)
    base, _ = shown(prim, base, param.unit)
    # the baseline's own value is the named location's: said only where that is claimed
    had = (f" (the baseline model has {num(base)}{unit} there)"
           if base is not None and claimed and (entry.get("parameters") or {}).get("location")
           else f" (the baseline model has {num(base)}{unit})" if base is not None
           and not (entry.get("parameters") or {}).get("location") else "")
    return f"{param.doc} {num(val)}{unit}{iv}{had}"


def _location_odds(rep: dict, entry: dict, locs) -> str:
    """'pedal pivot 55 %, torque tube 40 %' from the posterior's one-effect models."""
    post = rep.get("posterior") or {}
    p = {m["keys"][0]: m.get("probability") for m in post.get("models") or []
         if len(m.get("keys", [])) == 1}
    p.update(post.get("key") or {})         # P of each key, over the models holding it
    keys = [E.key_of(entry["name"], loc) for loc in locs]
    total = sum(p.get(k) or 0.0 for k in keys)
    if total <= 0 or any(p.get(k) is None for k in keys):
        return ""
    words = LOCATION_WORDS.get(entry["name"], {})
    return ", ".join(f"{words.get(E.split_key(k)[1], k)} {pct(p[k] / total)}" for k in keys)


def effect_sentence(rep: dict, entry: dict) -> str:
    """One named (or partial) effect as a sentence: what, where (the place when claimed, the
    set when not), how large with its 95 % interval, how probable, what it cannot be told
    from, and the next test that would tell them apart."""
    name = entry.get("name", "")
    what = EFFECT_WORDS.get(name, name)
    spec = E.EFFECTS.get(name)
    located = spec is not None and spec.locations != ("",)
    claimed = is_claimed(entry)
    parts = []
    if located and claimed:
        head = f"{what} {place_words(name, [entry['parameters'].get('location', '')])}"
    elif located:
        locs = location_set(entry)
        head = (f"{what} {place_words(name, locs)}" if len(locs) > 1 else
                f"{what} in the {CONNECTIONS.get(name, 'linkage')} (the record does not tell "
                f"where)")
    else:
        head = what
    parts.append(f"{head}: {_size_words(entry, claimed or not located)}")
    prob = entry.get("probability", entry.get("confidence"))
    if prob is not None:
        parts.append(f"probability {pct(prob)} that it is present")
    if located and not claimed and len(location_set(entry)) > 1:
        odds = _location_odds(rep, entry, location_set(entry))
        parts.append("the record cannot tell which place" + (f" ({odds})" if odds else ""))
    elif located and entry.get("location_confidence") is not None:
        parts.append(f"location {pct(entry['location_confidence'])} sure")
    others = [k for k in entry.get("ambiguity_set", []) if E.split_key(k)[0] != name]
    if others:
        parts.append("cannot be told from " + " or ".join(f"{key_words(k)} ({k})"
                                                         for k in others))
    nt = rep.get("next_test")
    if nt and (len(others) or (located and not claimed)):
        sep = set(nt.get("separates") or [])
        mine = set(entry.get("ambiguity_set", [])) | set(entry.get("location_set", []))
        if not sep or sep & mine:
            parts.append(f"to tell them apart, run {next_test_name(nt)} next")
    return "; ".join(parts) + "."


def next_test_name(nt: dict) -> str:
    """What ``next_test`` asks for: its maneuver, or its scenario file (synth --maneuver)."""
    m = nt.get("scenario_file") or nt.get("maneuver") or "?"
    kind = nt.get("kind")
    if nt.get("scenario_file") or str(m).endswith((".yaml", ".yml")):
        return f"the designed test {m}" + (f" ({kind})" if kind else "")
    return f"the {m} maneuver"


def _where_words(w: dict) -> str:
    label, factor = channel_words(w.get("channel", ""))
    regime = ", ".join(w.get("regime") or [])
    return (f"{label} {w.get('t0_s', 0.0):.2f}-{w.get('t1_s', 0.0):.2f} s"
            + (f" ({regime})" if regime else ""))


def gap_words(rep: dict) -> str:
    return (f"the model's gap to the record {pct(rep.get('gap_before'))} of the signals' span"
            f" before, {pct(rep.get('gap_after'))} after (noise floor "
            f"{pct(rep.get('noise_floor'))})")


def verdict_sentences(rep: dict) -> list:
    """The verdict as sentences (the first says what to do; the rest, one per effect)."""
    verdict = rep.get("verdict")
    nuis = rep.get("nuisance") or {}
    f = nuis.get("assumed")
    tol = f" and unit-to-unit tolerances of +-{pct(f)}" if f is not None else " and tolerances"
    if verdict == "none":
        p = (rep.get("posterior") or {}).get("p_none")
        return [f"Nothing to add to the model: the gap between record and model "
                f"({pct(rep.get('gap_before'))} of the signals' span) is within what sensor noise "
                f"(floor {pct(rep.get('noise_floor'))}){tol} explain"
                + (f"; probability {pct(p)} that nothing is missing" if p is not None else "")
                + "."]
    if verdict == "named":
        effects = rep.get("missing_effects") or []
        out = [effect_sentence(rep, e) for e in effects]
        out.append(f"Adding {'it' if len(effects) == 1 else 'them'} takes {gap_words(rep)}; "
                   f"{pct(rep.get('gap_reduction'))} of the gap removed.")
        return out
    # unexplained
    where = rep.get("unexplained_where") or []
    p = (rep.get("posterior") or {}).get("p_unexplained")
    first = ("A residual remains that no effect of the library explains"
             + (": " + "; ".join(_where_words(w) for w in where[:3]) if where else "")
             + (f" (probability {pct(p)})" if p is not None else "")
             + ". Look there for an effect the model lacks, or check the sensors; "
             "nothing is added.")
    out = [first]
    for e in rep.get("partial_effects") or []:
        out.append("Part of it: " + effect_sentence(rep, e))
    if rep.get("partial_effects"):
        out.append(f"With the partial effects: {gap_words(rep)}.")
    return out


def verdict_sentence(rep: dict) -> str:
    return " ".join(verdict_sentences(rep))


# ---------------------------------------------------------------------------------- channels
def channel_words(column: str) -> tuple:
    """('rudder (deg)', 1.0): a channel column in words with the unit it is shown in, and the
    factor from its value to that unit (``plots.diagnosis.channel_label``)."""
    return channel_label(column)


# ---------------------------------------------------------------------------------- scenario
# effect -> reported parameter -> (its scenario fields under the effect's path, how the
# parameter follows from them). Fields () : the path itself holds the value.
SCENARIO_KEYS = {
    "joint_friction": {"static_N": (("preload", "mu_static"), "preload x mu_static",
                                    lambda f: f["preload"] * f["mu_static"]),
                       "ratio": (("mu_static", "mu_dynamic"), "mu_static / mu_dynamic",
                                 lambda f: f["mu_static"] / f["mu_dynamic"])},
    "rod_end_backlash": {"clearance_m": (("clearance_m",), "clearance_m",
                                         lambda f: f["clearance_m"])},
    "valve_friction": {"static_N": (("static_N",), "static_N", lambda f: f["static_N"])},
    "cable_stretch": {"stiffness_factor": ((), "", lambda v: v)},
    "valve_deadband": {"overlap_m": ((), "", lambda v: v)},
    "pcu_support_compliance": {"stiffness_N_per_m": ((), "", lambda v: v)},
}


def scenario_comment(rep: dict, sc_aug, drive, per_effect: list, record: str) -> str:
    """The ``#`` lines heading an augmented scenario: the record, the verdict, and for each
    effect added (``per_effect``: [(report entry path, entry, its --set strings here)]) the
    scenario keys it sets and how each reported parameter follows from them, with the values
    of the scenario ``sc_aug`` (the file's own, loaded back)."""
    rec = str(record).replace("\n", " ")
    lines = [f"yaw-drake diagnose of {rec}: verdict {rep.get('verdict')} "
             f"(report.json and report.html beside this file).",
             "The baseline scenario driven by the record's input and conditions"
             + (f" (--set {', '.join(sorted({o.split('=', 1)[0] for o in drive.overrides}))})"
                if drive.overrides else "") + (", and added:" if per_effect else
                                               "; nothing added.")]
    for where, entry, sets in per_effect:
        eff, loc = entry["name"], entry.get("parameters", {}).get("location", "")
        lines.append(f"- {eff}{' at ' + loc if loc else ''} ({where}; {key_words(entry['key'])})")
        if not sets:
            lines.append("    adds nothing to this record's scenario: its baseline already "
                         "holds as much")
            continue
        paths = [s.split("=", 1)[0] for s in sets]
        lines.append(f"    sets {', '.join(paths)}"
                     + (" (its other fields: the nominal law at the new force)"
                        if eff == "joint_friction" else ""))
        spec = E.EFFECTS[eff]
        path = spec.path(loc)
        for p in spec.params:
            fields, formula, fn = SCENARIO_KEYS.get(eff, {}).get(p.key, (None, None, None))
            if fields is None:
                continue
            obj = get_field(sc_aug, path)
            if fields:
                vals = {k: float(getattr(obj, k)) for k in fields}
                expr = " ".join(f"{path}.{t}" if t in vals else t for t in formula.split())
                given = " ".join(f"{vals[t]:.6g}" if t in vals else t
                                 for t in formula.split())
                value = fn(vals)
                rhs = [expr, given] if len(fields) > 1 else [expr]
            else:
                value = fn(float(obj))
                rhs = [path]
            unit = "" if p.unit == "-" else f" {p.unit}"
            pad = " " * (4 + len(p.key))
            lines.append(f"    {p.key} = {rhs[0]}")
            lines += [f"{pad} = {r}" for r in rhs[1:]]
            lines.append(f"{pad} = {value:.6g}{unit}  (report: {where}.parameters.{p.key})")
        if loc:
            lines.append(f"    location = {loc}: the key {path} "
                         f"(report: {where}.parameters.location)")
    return "".join(f"# {ln}\n" for ln in lines)


# ---------------------------------------------------------------------------------- HTML
CSS = """
body{font-family:sans-serif;max-width:1000px;margin:1em auto;padding:0 1em;color:#111;
font-size:14px;line-height:1.35}
h1{font-size:1.35em;margin:.2em 0}h2{font-size:1.1em;margin:1.1em 0 .3em;border-bottom:1px
solid #ccc}.verdict{background:#f4f6fb;border-left:6px solid #2b5fad;padding:.6em .9em}
.verdict.none{border-color:#2e8b57}.verdict.unexplained{border-color:#c77700}
.verdict p{margin:.35em 0}.verdict p:first-child{font-size:1.12em;font-weight:bold}
table{border-collapse:collapse;margin:.3em 0;font-size:.92em}td,th{border:1px solid #ccc;
padding:2px 6px;text-align:left;vertical-align:top}th{background:#f0f0f0}td.n{text-align:right}
img{max-width:100%;height:auto;display:block;margin:.3em 0}.small{color:#555;font-size:.85em}
code{font-size:.95em}
"""


def _esc(x) -> str:
    return html.escape(str(x), quote=True)


def _table(head, rows, numeric=()) -> str:
    out = ["<table>" + ("<tr>" + "".join(f"<th>{_esc(h)}</th>" for h in head) + "</tr>"
                        if any(head) else "")]
    for r in rows:
        out.append("<tr>" + "".join(
            f"<td class=\"n\">{_esc(c)}</td>" if i in numeric else f"<td>{_esc(c)}</td>"
            for i, c in enumerate(r)) + "</tr>")
    return "".join(out) + "</table>"


def _candidate_rows(rep: dict) -> tuple:
    """(head, rows, numeric columns) of the candidate table: the posterior's models with their
    probabilities, or the candidates of the rounds when the report has no posterior."""
    cands = rep.get("candidates") or []
    g0 = rep.get("gap_before") or 0.0
    by_key = {}
    for c in cands:
        if c.get("fitted") and c.get("round") == 1:
            by_key.setdefault(c["key"], c)
    models = (rep.get("posterior") or {}).get("models")
    if models:
        rows = []
        for m in sorted(models, key=lambda m: -(m.get("probability") or 0.0))[:15]:
            c = by_key.get(m["keys"][0]) if len(m.get("keys", [])) == 1 else None
            rows.append((m.get("label", " + ".join(m.get("keys", []))),
                         pct(m.get("probability"), 3),
                         key_words(m.get("label", "")),
                         _added(c) if c else "",
                         pct(1.0 - c["gap_after"] / g0) if c and c.get("gap_after") is not None
                         and g0 > 0 else ""))
        return (("candidate", "probability", "meaning", "size added (fit)",
                 "gap removed"), rows, (1, 4))
    rows = []
    for c in cands:
        if not c.get("fitted"):
            continue
        rows.append((c["key"], c.get("round"), key_words(c["key"]), _added(c),
                     pct(1.0 - c["gap_after"] / g0) if c.get("gap_after") is not None and g0 > 0
                     else ""))
    return ("candidate", "round", "meaning", "size added (fit)", "gap removed"), rows, (1, 4)


def _added(c: dict) -> str:
    spec = E.EFFECTS.get(c.get("name"))
    if spec is None or c.get("size") is None:
        return ""
    unit = spec.size_unit
    val = c["size"]
    prim = spec.primary()
    if unit != "-" and prim in SHOWN_UNIT:
        val, unit = shown(prim, val, unit)
    return f"{num(val)}{'' if unit == '-' else ' ' + unit}"


def probability_svg(rep: dict) -> str:
    """An inline SVG bar chart of the candidates' probabilities (%), best first (at most 12
    bars and one of the rest); the share of the gap each fitted candidate removes when the
    report has no probabilities."""
    models = (rep.get("posterior") or {}).get("models")
    if models:
        ms = sorted(models, key=lambda m: -(m.get("probability") or 0.0))
        bars = [(m.get("label", ""), m.get("probability") or 0.0) for m in ms[:12]]
        rest = sum(m.get("probability") or 0.0 for m in ms[12:])
        if len(ms) > 12:
            bars.append((f"the other {len(ms) - 12}", rest))
        axis = "probability (%)"
    else:
        g0 = rep.get("gap_before") or 0.0
        bars = [(c["key"], max(0.0, 1.0 - c["gap_after"] / g0))
                for c in rep.get("candidates") or []
                if c.get("fitted") and c.get("gap_after") is not None and g0 > 0][:12]
        axis = "share of the gap removed when it is added (%)"
    if not bars:
        return ""
    named = {e.get("key") for e in (rep.get("missing_effects") or []) +
             (rep.get("partial_effects") or [])}
    if rep.get("verdict") in ("none", "unexplained"):
        named.add(rep["verdict"])
    lw, bw, h = 300, 420, 20
    height = h * len(bars) + 40
    out = [f'<svg width="{lw + bw + 70}" height="{height}" '
           f'font-family="sans-serif" font-size="12" role="img">']
    for i, (label, v) in enumerate(bars):
        y = 6 + i * h
        w = max(0.0, min(1.0, v)) * bw
        color = "#c0392b" if label in named else "#2b5fad"
        out.append(f'<text x="{lw - 6}" y="{y + 13}" text-anchor="end">{_esc(label)}</text>'
                   f'<rect x="{lw}" y="{y + 2}" width="{w:.1f}" height="{h - 6}" '
                   f'fill="{color}"/><text x="{lw + w + 4:.1f}" y="{y + 13}">'
                   f'{_esc(pct(v, 3))}</text>')
    y0 = 6 + len(bars) * h
    for t in (0, 25, 50, 75, 100):
        x = lw + bw * t / 100
        out.append(f'<line x1="{x}" y1="4" x2="{x}" y2="{y0}" stroke="#bbb" '
                   f'stroke-width="0.5"/><text x="{x}" y="{y0 + 14}" text-anchor="middle">'
                   f'{t}</text>')
    out.append(f'<text x="{lw + bw / 2}" y="{y0 + 30}" text-anchor="middle">{_esc(axis)}; '
               f'red: the verdict</text></svg>')
    return "".join(out)


def _images(paths, budget: int) -> dict:
    """path -> PNG bytes of the plots, scaled down together (Pillow) when they exceed
    ``budget`` bytes of base64."""
    data = {}
    for p in paths:
        p = Path(p)
        if p.is_file():
            data[p] = p.read_bytes()
    total = sum(len(b) for b in data.values()) * 4 / 3
    if total <= budget or not data:
        return data
    from PIL import Image
    scale = math.sqrt(budget / total) * 0.9
    for p, b in list(data.items()):
        im = Image.open(io.BytesIO(b))
        im = im.resize((max(1, int(im.width * scale)), max(1, int(im.height * scale))),
                       Image.LANCZOS)
        buf = io.BytesIO()
        im.save(buf, format="PNG", optimize=True)
        data[p] = buf.getvalue()
    log.info("report.html: plots scaled by %.2f to stay under %d bytes", scale, budget)
    return data


def _img(data: bytes, alt: str, suffix=".png") -> str:
    mime = "image/svg+xml" if suffix == ".svg" else "image/png"
    return (f'<img alt="{_esc(alt)}" src="data:{mime};base64,'
            f'{base64.b64encode(data).decode("ascii")}">')


def _resolve(path, out: Path):
    if not path:
        return None
    p = Path(path)
    return p if p.is_absolute() else out / p


def page(rep: dict, out) -> str:
    """The HTML text of the one-page report of ``rep``, with the plots found in ``out``."""
    out = Path(out)
    verdict = rep.get("verdict", "")
    files = rep.get("files") or []
    title = ", ".join(Path(f.get("file", "")).name for f in files) or "record"
    plots = [Path(p) for p in (rep.get("outputs") or {}).get("plots", [])]
    plots = [out / p.name for p in plots if p.name.startswith(("traces_", "residuals_"))]
    nt = rep.get("next_test") or None
    nt_plot = _resolve(nt.get("plot"), out) if nt else None
    budget = MAX_BYTES - 120_000       # the text, the table and the SVG
    imgs = _images(plots + ([nt_plot] if nt_plot and nt_plot.suffix == ".png" else []), budget)
    s = [f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
         f"<title>Diagnosis: {_esc(title)}</title><style>{CSS}</style></head><body>",
         f"<h1>Diagnosis of {_esc(title)}</h1>",
         "<p class=\"small\">" + _esc("; ".join(
             f"{Path(f.get('file', '')).name}: {f.get('maneuver')}, {f.get('samples')} samples, "
             f"channels {', '.join(f.get('channels', []))}" for f in files)) + "</p>"]
    sent = verdict_sentences(rep)
    s.append(f"<div class=\"verdict {_esc(verdict)}\">"
             + "".join(f"<p>{_esc(t)}</p>" for t in sent) + "</div>")
    # candidates
    head, rows, numeric = _candidate_rows(rep)
    s.append("<h2>Candidates</h2>")
    s.append(_table(head, rows, numeric))
    svg = probability_svg(rep)
    if svg:
        s.append(svg)
    # next test
    if nt:
        s.append("<h2>The next test</h2>")
        items = [("run", next_test_name(nt))]
        if nt.get("scenario_file"):
            items.append(("scenario file", f"{nt['scenario_file']} (synth --maneuver accepts it)"))
        if nt.get("separates"):
            items.append(("separates", ", ".join(nt["separates"])))
        for k in ("reason", "why"):
            if nt.get(k):
                items.append(("why", nt[k]))
        s.append(_table(("", ""), items))
        if nt_plot is not None:
            if nt_plot in imgs:
                s.append(_img(imgs[nt_plot], "the next test's profile and predicted responses"))
            elif nt_plot.suffix == ".svg" and nt_plot.is_file():
                s.append(_img(nt_plot.read_bytes(), "the next test", ".svg"))
            else:
                s.append(f"<p class=\"small\">plot: {_esc(nt.get('plot'))}</p>")
    # plots
    s.append("<h2>Record, baseline and augmented model</h2>")
    for p in plots:
        if p in imgs:
            kind = "traces" if p.name.startswith("traces_") else "residuals"
            s.append(_img(imgs[p], f"{kind} {p.stem}"))
    s.append("<p class=\"small\">Shaded: the windows where the baseline's residual stands above "
             "noise and nuisance. Residuals: measured minus model after each sensor's scale "
             "and bias are fitted within their tolerance.</p>")
    # the gap, nuisance, cost
    s.append("<h2>Gap, nuisance, cost</h2>")
    nuis = rep.get("nuisance") or {}
    cost = rep.get("cost") or {}
    items = [("gap before (baseline)", pct(rep.get("gap_before"), 3) + " of span"),
             ("gap after (augmented)", pct(rep.get("gap_after"), 3) + " of span"),
             ("noise floor", pct(rep.get("noise_floor"), 3) + " of span"),
             ("gap removed", pct(rep.get("gap_reduction"), 3))]
    if nuis:
        items.append(("nuisance assumed", f"+-{pct(nuis.get('assumed'))} "
                                          f"({nuis.get('source', '?')})"))
    if nuis.get("estimate") is not None:
        lo, hi = nuis.get("interval_95") or (None, None)
        items.append(("nuisance the record shows",
                      f"{pct(nuis['estimate'])} [{pct(lo)}, {pct(hi)}] (95 %"
                      + ("; an upper bound" if nuis.get("upper_bound") else "") + ")"
                      + ("" if nuis.get("consistent") is None else
                         "; the assumed level is consistent with it" if nuis["consistent"]
                         else "; the assumed level is NOT consistent with it")))
    items += [("model runs", cost.get("model_runs", "?")),
              ("wall time", f"{num(cost.get('wall_s'))} s"),
              ("thresholds", (rep.get("thresholds") or {}).get("calibration_file", "?"))]
    for f in files:
        name = Path(f.get("file", "")).name
        items.append((f"{name}", f"gap {pct(f.get('gap_before'), 3)} -> "
                                 f"{pct(f.get('gap_after'), 3)}, noise floor "
                                 f"{pct(f.get('noise_floor'), 3)}; driven by "
                                 f"{(f.get('input') or {}).get('channel')} "
                                 f"({(f.get('input') or {}).get('mode')})"))
    s.append(_table(("", ""), items))
    s.append(f"<p class=\"small\">Gap: {_esc(rep.get('gap_metric', ''))}.</p>")
    # data quality
    s.append("<h2>Data quality</h2>")
    dq = rep.get("data_quality") or {}
    chans = sorted(set(dq.get("rates_hz", {})) | set(dq.get("masked_share", {})))
    gaps = dq.get("gaps") or []
    if chans:
        s.append(_table(("channel", "rate (Hz)", "masked", "gaps"),
                        [(channel_words(c)[0], num(dq.get("rates_hz", {}).get(c)),
                          pct(dq.get("masked_share", {}).get(c, 0.0)),
                          sum(1 for g in gaps if g.get("channel") == c)) for c in chans],
                        (1, 2, 3)))
    if gaps:
        s.append(_table(("file", "channel", "from (s)", "to (s)", "samples", "kind"),
                        [(Path(g.get("file", "")).name, g.get("channel"), num(g.get("t0_s")),
                          num(g.get("t1_s")), g.get("samples"), g.get("kind"))
                         for g in gaps[:30]], (2, 3, 4)))
        if len(gaps) > 30:
            s.append(f"<p class=\"small\">and {len(gaps) - 30} more gaps (report.json).</p>")
    else:
        s.append("<p>No gaps.</p>")
    notes = dq.get("notes") or []
    for f in files:
        if (f.get("input") or {}).get("note"):
            notes = notes + [f"{Path(f.get('file', '')).name}: {f['input']['note']}"]
    if notes:
        s.append("<ul>" + "".join(f"<li>{_esc(n)}</li>" for n in notes) + "</ul>")
    outs = rep.get("outputs") or {}
    s.append("<p class=\"small\">Written beside this page: report.json (every figure), "
             "augmented_scenario.yaml (the model with what was added; "
             "<code>yaw-drake simulate</code> loads it)"
             + (f", {_esc(', '.join(Path(p).name for p in outs.get('plots', [])))}"
                if outs.get("plots") else "") + ".</p></body></html>")
    return "".join(s)


def write(rep: dict, out) -> Path:
    """``report.html`` of ``rep`` into ``out`` (atomic, ``runtime.outputs``)."""
    text = page(rep, out)
    if len(text.encode("utf-8")) > MAX_BYTES:
        log.warning("report.html is %d bytes (over %d)", len(text.encode("utf-8")), MAX_BYTES)
    return outputs.write_text(out, NAME, text)
