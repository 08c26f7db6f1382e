"""Two studies of one design side by side (the closed-loop answer), on stores written here."""
import json

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from yaw_drake.doe import designs
from yaw_drake.doe.compare import compare
from yaw_drake.errors import InputError


def fake_store(d, y, onset, coded=None):
    d.mkdir()
    coded = designs.full_factorial(2) if coded is None else coded
    rows = [{"run_id": i + 1, "status": "done", "coded_a": float(c[0]), "coded_b": float(c[1]),
             "kick_objective_deg": float(v), "kick_onset_s": float(o)}
            for i, (c, v, o) in enumerate(zip(coded, y, onset))]
    pq.write_table(pa.Table.from_pylist(rows), d / "results.parquet")
    (d / "summary.json").write_text(json.dumps({"objective": "kick_objective_deg",
                                                "kick_column": "kick_objective_deg",
                                                "runs": [{"thesis": 0.1}] * 4}))
    return d


def test_compare_two_loops(tmp_path):
    a = fake_store(tmp_path / "open", [0.10, 0.12, 0.14, 0.16], [10, 10, 10, 10])
    b = fake_store(tmp_path / "closed", [0.05, 0.09, 0.06, 0.10], [9, 9, 9, 9])
    res = compare(a, b, tmp_path / "cmp")
    assert res["amplitude"]["ratio_mean"] == pytest.approx(np.mean([0.5, 0.75, 6 / 14, 10 / 16]))
    eff = {e["term"]: e for e in res["effects"]}
    # open loop: a 0.04, b 0.02; closed: a 0.01, b 0.04 -> the ranking swaps
    assert eff["a"]["open"] == pytest.approx(0.04) and eff["b"]["closed"] == pytest.approx(0.04)
    assert eff["a"]["open_rank"] == 1 and eff["b"]["closed_rank"] == 1
    assert res["timing"]["kick_onset_s"]["mean_change"] == pytest.approx(-1.0)
    assert ((tmp_path / "cmp" / "loops.png").is_file()
            and (tmp_path / "cmp" / "compare.md").is_file())


def test_compare_refuses_other_designs(tmp_path):
    a = fake_store(tmp_path / "a", [1, 2, 3, 4], [0] * 4)
    b = fake_store(tmp_path / "b", [1, 2, 3, 4], [0] * 4, coded=-designs.full_factorial(2))
    with pytest.raises(InputError, match="other levels"):
        compare(a, b, tmp_path / "c")
    with pytest.raises(InputError, match="no finished study"):
        compare(a, tmp_path / "nowhere", tmp_path / "c")
