"""Route 1's study gives what it gave before the study layer was split (issue 23): its
fingerprint, and with the tests' stand-in simulation (fakes.FakeSimulation, deterministic) the
journal's values and best.json's. A regression check, not a physics one: the figures below
are this project's own, recorded at commit b4bc8db (StudyRun, before the split) and
identical after it; the real simulation's journal of ``tcsim run studies/route01.yaml
--max-evals 6`` was compared the same way (the same six QF1 values to the last digit)."""

import json

import pytest

from tcsim import geometry, jit
from tcsim.study import load_study

FINGERPRINT = "82c118b3d8ab9b65"  # Route 1 as studies/route01.yaml resolves
# (i, QF) of the journal with i_lim 8, the optimum's coefficients
ROUTE01 = {
    "journal": [(1, 0.08101529146828625), (2, 0.08096200656267223), (3, 0.08101434902982771),
                (4, 0.08096885055446504), (5, 0.08097069531913931), (6, 0.08096140874324967),
                (7, 0.08096145507381018), (8, 0.08096299346886547)],
    "best": {"3": 0.03544633831776519, "4": 0.1968304925233522, "5": -0.07873219700934088},
    "QF_parabola": 0.09189993450546334,
}
# with two cases (80 km/h, 95 km/h weighted 2) and the aggregate max
CASES = {"cases": [{"speed_kmh": 80}, {"speed_kmh": 95, "weight": 2}],
         "objective": {"aggregate": "max"}}
ROUTE01_CASES = {
    "journal": [(1, 0.10450153024535455), (2, 0.10441108994899025), (3, 0.10445204867661016),
                (4, 0.1044081439699864), (5, 0.10441893384808952), (6, 0.10440560435380819),
                (7, 0.10440567177698222), (8, 0.10440544670289745)],
    "best": {"3": 0.04374681011748005, "4": 0.18437978482377987, "5": -0.07375191392951194},
    "QF_parabola": 0.11854675317765641,
    "QF_cases": {"v80": 0.06214226682513491, "v95": 0.10440544670289745},
}


def test_route01_fingerprint_is_unchanged():
    if not jit.ENABLED:
        pytest.skip("the fingerprint of the interpreted contact code differs by design")
    assert load_study("route01").fingerprint() == FINGERPRINT


@pytest.mark.parametrize("overrides, expected", [({}, ROUTE01), (CASES, ROUTE01_CASES)],
                         ids=["route01", "route01_cases"])
def test_route01_journal_is_unchanged(tmp_path, fake, overrides, expected):
    study = load_study("route01", output=tmp_path, optimizer={"i_lim": 8}, **overrides)
    result = study.run(out_dir=tmp_path, progress=False)
    journal = [json.loads(line) for line in (tmp_path / "evaluations.jsonl").open()]
    assert [(r["i"], r["QF"]) for r in journal] == expected["journal"]
    assert {r["status"] for r in journal} == {"ok"}
    # the same values; their keys are the paper's names since issue 24 ("5" -> "A5")
    assert result.best["coefficients"] == geometry.coefficient_names(expected["best"])
    assert result.QF_parabola == expected["QF_parabola"]
    assert result.best.get("QF_cases") == expected.get("QF_cases")
