"""The fleet study's words: ``fleet_report.md`` and the one-page ``fleet_report.html`` (the
answer in sentences, the limits to write into a maintenance manual in the manual's units and
what each buys, the Sobol indices with their intervals, the plots embedded, the cost), both
made of the summary dict alone (``doe.fleet``) and the plots beside it."""
import base64
import html
from pathlib import Path

from ..runtime import outputs
from ..units import si_factor


def _pct(p):
    return "n/a" if p is None else f"{100 * p:.2f} %"


def manual_value(t: dict, key: str) -> str:
    """A limit (``from``, ``to``, ``floor``) in the manual's unit when the study names one."""
    v = t[key]
    unit = t.get("manual_unit") or ""
    if unit and t.get("unit"):
        k, z = si_factor(unit, t["unit"], "fleet limit unit")
        return f"{(v - z) / k:.4g} {unit}"
    return f"{v:.4g} {t.get('unit') or ''}".strip()


def answer(s: dict) -> list:
    """The answer as sentences (the report's head, the HTML's and the markdown's)."""
    r, a = s["reliability"], s["allocation"]
    v = a["verified"]
    out = [f"Over the fleet as maintained today, P(|{r['response']}| > {r['threshold']:.3g} deg) "
           f"is {_pct(r['p_exceed'])} (95 % exact interval {_pct(r['ci95'][0])} to "
           f"{_pct(r['ci95'][1])}; {r['exceedances']} of {r['runs']} runs).",
           f"The threshold: {r['threshold_how']}."]
    if v is None:
        out.append(f"No set of limits within the allowed tightening meets "
                   f"{_pct(a['target_p'])}: at the tightest the metamodel gives "
                   f"{_pct(a['predicted_p'])}. The kick is then not a question of these "
                   "tolerances alone.")
        return out
    word = "under" if v["passed"] else "NOT under"
    out.append(f"With the limits below, a fresh Monte Carlo of {v['runs']} aircraft gives "
               f"{_pct(v['p_exceed'])} (95 % {_pct(v['ci95'][0])} to {_pct(v['ci95'][1])}): "
               f"its upper bound is {word} the target {_pct(a['target_p'])}.")
    return out


def limit_rows(a: dict) -> list:
    rows = []
    for name, t in a["tolerances"].items():
        rows.append([name, t["side"], manual_value(t, "from"), manual_value(t, "to"),
                     f"{100 * t['relative_tightening']:.0f} %",
                     "" if t.get("buys") is None else _pct(t["buys"])])
    return rows


LIMIT_HEAD = ["factor", "limit", "in force", "allocated", "tightening",
              "P(exceed) this tightening removes alone"]


def sobol_rows(s: dict) -> list:
    def iv(d, k):
        lo, hi = d[f"{k}_ci95"]
        return f"{d[k]:.3f} [{lo:.3f}, {hi:.3f}]"
    return [[n, iv(d, "S1"), iv(d, "ST")]
            for n, d in sorted(s["sobol"].items(), key=lambda kv: -kv[1]["ST"])]


def cost_line(s: dict) -> str:
    c = s["cost"]
    rate = ("" if c.get("runs_per_minute_per_worker") is None else
            f"; {c['runs_per_minute_per_worker']:.1f} runs per minute per worker")
    return (f"{c['runs']} runs ({c['runs_computed_now']} computed now) on {c['workers']} "
            f"workers{rate}; {c['wall_s'] / 60:.1f} min in all.")


def markdown(s: dict) -> str:
    lines = ["# The fleet answer", ""] + [f"{x}" for x in answer(s)] + [""]
    a = s["allocation"]
    if a["verified"] is not None:
        lines += ["| " + " | ".join(LIMIT_HEAD) + " |", "|" + " --- |" * len(LIMIT_HEAD)]
        lines += ["| " + " | ".join(r) + " |" for r in limit_rows(a)]
    lines += ["", f"Sobol indices, S1 and ST with 95 % bootstrap intervals "
              f"({s['sobol_detail'].get('method', '')}; "
              f"{s['sobol_detail'].get('assumption', '')}):", "",
              "| factor | S1 | ST |", "| --- | --- | --- |"]
    lines += ["| " + " | ".join(r) + " |" for r in sobol_rows(s)]
    lines += ["", "Cost: " + cost_line(s)]
    return "\n".join(lines) + "\n"


def _table(head, rows) -> str:
    h = "".join(f"<th>{html.escape(str(x))}</th>" for x in head)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in r) + "</tr>"
                   for r in rows)
    return f"<table><tr>{h}</tr>{body}</table>"


def page(s: dict, out) -> str:
    out = Path(out)
    parts = ["<!doctype html><html><head><meta charset='utf-8'><title>The fleet answer"
             "</title><style>body{font-family:sans-serif;max-width:60em;margin:1em auto;}"
             "td,th{border:1px solid #ccc;padding:2px 6px;}table{border-collapse:collapse;}"
             "img{max-width:48%;}</style></head><body><h1>The fleet answer</h1>"]
    parts += [f"<p>{html.escape(x)}</p>" for x in answer(s)]
    a = s["allocation"]
    if a["verified"] is not None:
        parts += ["<h2>Limits for the maintenance manual</h2>", _table(LIMIT_HEAD,
                                                                        limit_rows(a))]
    parts += ["<h2>What the kick depends on (Sobol indices, 95 % bootstrap intervals)</h2>",
              f"<p>{html.escape(s['sobol_detail'].get('assumption', ''))}</p>",
              _table(["factor", "S1", "ST"], sobol_rows(s))]
    imgs = []
    for p in s.get("plots", []):
        p = Path(p)
        p = p if p.is_absolute() else out / p
        if p.is_file():
            imgs.append(f"<img alt='{html.escape(p.stem)}' src='data:image/png;base64,"
                        f"{base64.b64encode(p.read_bytes()).decode('ascii')}'>")
    parts += ["<h2>Plots</h2>"] + imgs
    parts += [f"<p>Cost: {html.escape(cost_line(s))}</p></body></html>"]
    return "".join(parts)


def write(s: dict, out) -> list:
    """fleet_report.md and fleet_report.html in ``out``; their paths."""
    return [outputs.write_text(out, "fleet_report.md", markdown(s)),
            outputs.write_text(out, "fleet_report.html", page(s, out))]
