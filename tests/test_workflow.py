"""The CI check that claim verdicts do not regress (msk.repro.workflow.verdict_regressions)."""

import pandas as pd
import pytest

from msk.repro.workflow import verdict_regressions


def claims(**verdicts):
    return pd.DataFrame({"id": list(verdicts), "verdict": list(verdicts.values())})


def test_worse_verdicts_are_reported_and_equal_or_better_ones_are_not():
    baseline = claims(C1="reproduced", C2="reproduced with a difference", C3="not reproduced",
                      C4="reproduced")
    current = claims(C1="reproduced with a difference", C2="reproduced", C3="not reproduced",
                     C4="reproduced")
    found = verdict_regressions(baseline, current)
    assert len(found) == 1 and found[0].startswith("C1:")


def test_a_claim_missing_from_the_run_counts_as_not_measured():
    found = verdict_regressions(claims(C5="not reproduced", C6="not measured"), claims())
    assert found == ["C5: 'not reproduced' in the baseline, 'not measured' now"]


def test_an_unchecked_claim_may_get_worse():
    baseline = claims(C10="reproduced", C11="reproduced")
    current = claims(C10="not reproduced", C11="not reproduced")
    assert [line[:4] for line in verdict_regressions(baseline, current, unchecked=["C11"])] == ["C10:"]


def test_an_unknown_verdict_is_an_error_naming_it():
    with pytest.raises(ValueError, match="'passed'"):
        verdict_regressions(claims(C1="passed"), claims(C1="reproduced"))
