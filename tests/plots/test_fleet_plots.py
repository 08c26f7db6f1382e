"""The fleet pictures: real PNGs of a sensible size, and what is drawn is what was passed (the
band around the running estimate, the whiskers around the indices, the limits' moves)."""
import numpy as np
import pytest

from yaw_drake.doe import reliability
from yaw_drake.plots import fleet

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def drawn(monkeypatch):
    """The figures as they are saved (the real writer still runs)."""
    figs, real = [], fleet._save

    def keep(fig, path):
        figs.append(fig)
        return real(fig, path)

    monkeypatch.setattr(fleet, "_save", keep)
    return figs


def _is_png(path):
    data = path.read_bytes()
    return data[:8] == PNG and 10_000 < len(data) < 2_000_000


def test_convergence_plot_band_holds_the_estimate(tmp_path, drawn):
    m = np.random.default_rng(0).random(3000) < 0.02
    conv = reliability.convergence(m)
    out = fleet.convergence_plot(conv, 0.01, "|kick| > 0.12 deg", tmp_path / "conv.png")
    assert _is_png(out)
    ax = drawn[0].axes[0]
    line = next(ln for ln in ax.get_lines() if ln.get_label() == "running estimate")
    x, y = line.get_data()
    band = ax.collections[0].get_paths()[0].vertices
    for xi, yi in zip(x, y):
        at = band[np.isclose(band[:, 0], xi)][:, 1]
        assert at.min() - 1e-12 <= yi <= at.max() + 1e-12
    assert ax.get_xscale() == "log"
    target = [ln for ln in ax.get_lines() if ln.get_label().startswith("target")]
    assert target and target[0].get_ydata()[0] == 0.01


def test_sobol_plot_whiskers_are_the_intervals(tmp_path, drawn):
    idx = {"summing_clearance": {"S1": 0.5, "S1_ci95": [0.4, 0.6], "ST": 0.7,
                                 "ST_ci95": [0.6, 0.8]},
           "input_clearance": {"S1": 0.1, "S1_ci95": [0.05, 0.2], "ST": 0.2,
                               "ST_ci95": [0.1, 0.3]}}
    out = fleet.sobol_plot(idx, tmp_path / "sobol.png",
                           labels={"summing_clearance": "summing gap"})
    assert _is_png(out)
    ax = drawn[0].axes[0]
    heights = sorted(round(p.get_height(), 9) for p in ax.patches)
    assert heights == [0.1, 0.2, 0.5, 0.7]
    ends = sorted(round(float(v), 9) for c in ax.collections for seg in c.get_segments()
                  for v in seg[:, 1])
    assert ends == sorted([0.4, 0.6, 0.6, 0.8, 0.05, 0.2, 0.1, 0.3])
    assert "summing gap" in [t.get_text() for t in ax.get_xticklabels()]


def test_allocation_plot(tmp_path, drawn):
    res = {"limits": {"gap": 0.0002, "stiction": 40.0}, "p": 0.004, "p_from": 0.02,
           "target": 0.005, "feasible": True, "buys": {"gap": 0.015, "stiction": 0.0},
           "path": [{"limits": {"gap": 0.0004, "stiction": 40.0}}]}
    out = fleet.allocation_plot(res, {"gap": ("summing gap", "in", 39.37),
                                      "stiction": ("valve stiction", "N")},
                                tmp_path / "alloc.png")
    assert _is_png(out)
    ax, axb = drawn[0].axes
    texts = [t.get_text() for t in ax.texts]
    assert any("0.01575 -> 0.007874 in" in t for t in texts)
    assert sorted(p.get_width() for p in axb.patches) == [0.0, 0.015]
