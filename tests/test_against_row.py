"""benchmarks/against_row.py: the stored benchmark's learners judged against another analytic row."""

import importlib.util
import json
from pathlib import Path

import pytest

from agents import benchmark

ROOT = Path(__file__).parent.parent
_SPEC = importlib.util.spec_from_file_location("against_row", ROOT / "benchmarks" / "against_row.py")
against_row = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(against_row)


@pytest.fixture(scope="module")
def stored():
    return json.loads((ROOT / "docs" / "benchmark.json").read_text())


def test_rebased_on_the_reference_is_the_stored_benchmark(stored):
    heading = {k: v for k, v in stored.items() if k.startswith("Parafoil9DOF-Heading-v0|strong")}
    rebased = against_row.rebased(heading, "NDI (best)")
    for key, entry in rebased.items():
        assert benchmark.close(entry["reference"], stored[key]["reference"], rtol=0.0)
        for algo, rl in entry["rl"].items():
            assert benchmark.close(rl, {k: v for k, v in stored[key]["rl"][algo].items() if k != "runs"}, rtol=0.0)


def test_rebased_on_another_row_judges_every_learner_against_it(stored):
    some = {k: v for k, v in stored.items() if k.endswith("|mismatch")}       # one condition of each task
    rebased = against_row.rebased(some, "NDI + pumped turns")
    assert list(rebased) == ["Parafoil9DOF-Heading-v0|mismatch"]                  # heading's row only
    for key, entry in rebased.items():
        row = benchmark.score(stored[key]["controllers"]["NDI + pumped turns"], "heading_excess_deg", "heading")
        assert entry["reference"] == {"name": "NDI + pumped turns", "iqm": benchmark.iqm_ci([row])[0],
                                      "ci95": list(benchmark.iqm_ci([row])[1:])}
        for algo, rl in entry["rl"].items():
            assert rl["iqm"] == stored[key]["rl"][algo]["iqm"]                  # the learner's own rows
            assert rl["paired"]["difference"] == pytest.approx(rl["iqm"] - entry["reference"]["iqm"], abs=1e-12)
