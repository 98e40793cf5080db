"""The paper's manoeuvres (Sec. IV-V) as the validation table reports them."""

import json

import pytest

from reports import paper

KEY_ROWS = [
    "height lost in the first 25 s (m)", "range covered in the first 25 s (m)",
    "full-brake trim glide angle at mu 9 (deg)", "full-brake trim alpha_p at mu 9 (deg)",
    "peak pitch-up after the ramp starts (s)", "recovery at mu 9: alpha_p 30 s after release (deg)",
    "no recovery at mu 6: alpha_p 30 s after release (deg)",
    "steady yaw rate r_p at delta_a 0.24 (deg/s)", "height lost in 3.5 turns at delta_a 0.24 (m)",
    "yaw rate ratio delta_a 0.12 / 0.24", "alpha_p in the delta_a 0.05 turn (deg)",
]


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    paper.main(["--out", str(out), "--no-figures"])
    return {row["quantity"]: row for row in json.loads((out / "validation.json").read_text())}


@pytest.mark.parametrize("quantity", KEY_ROWS)
def test_paper_quantity_is_reproduced(table, quantity):
    row = table[quantity]
    assert row["passed"], row
