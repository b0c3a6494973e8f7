"""Recomputes with scipy the Welch t-test reference numbers pasted into tests/report.rs.

tests/report.rs builds episodes with these normalized legibility scores and asserts that
`report::compute_results` gives these t, df and p to 1e-9; this test keeps the constants tied
to scipy. Change a case here and in tests/report.rs together.
"""

import pytest
import scipy.stats

SCORES = {
    "legibility-diffuser": [1.10, 0.95, 1.25, 1.02, 0.88, 1.17],
    "diffusion-policy": [0.62, 0.91, 0.45, 0.80, 0.71],
    "oracle": [1.30, 1.28, 1.33],
    "dataset": [0.20, 0.50, 0.90, 0.35],
}

# (a, b, t, df, p), as in tests/report.rs
CASES = [
    ("legibility-diffuser", "dataset", 3.570983710078309, 3.8600300892800647, 0.02478946741896915),
    ("legibility-diffuser", "diffusion-policy", 3.76092878538723, 7.59490272611973, 0.006086087128203828),
    ("legibility-diffuser", "oracle", -4.140154250941398, 5.62102918317704, 0.006997877474947478),
    ("oracle", "dataset", 5.395024493834714, 3.0557705446381775, 0.01189962676193848),
    ("oracle", "diffusion-policy", 7.587375796673231, 4.2690969810276895, 0.0012417396622202805),
]


@pytest.mark.parametrize("a, b, t, df, p", CASES)
def test_report_ttests_match_scipy(a, b, t, df, p):
    result = scipy.stats.ttest_ind(SCORES[a], SCORES[b], equal_var=False)
    # scipy now against scipy when the constants were pasted: the same algorithms, another
    # CPU's libm at most (a few ulps per call, some hundred calls): 1e-12 is thousands of ε.
    assert float(result.statistic) == pytest.approx(t, rel=1e-12, abs=0)
    assert float(result.df) == pytest.approx(df, rel=1e-12, abs=0)
    assert float(result.pvalue) == pytest.approx(p, rel=1e-12, abs=0)
