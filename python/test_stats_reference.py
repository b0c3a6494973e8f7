"""Recomputes with scipy the Welch t-test reference numbers pasted into src/stats/welch.rs.

The Rust tests assert statrs-based Welch tests against these constants to 1e-9; this test
keeps the constants tied to scipy. Change a case here and in src/stats/welch.rs together.
"""

import pytest
import scipy.stats

# name: (a, b, t, df, p), as in src/stats/welch.rs
CASES = {
    "separated": (
        [0.68, 0.91, 0.45, 0.77, 0.83, 0.59, 0.72, 0.94],
        [0.41, 0.55, 0.38, 0.62, 0.29, 0.47],
        3.733644626657403,
        11.999678357617883,
        0.0028550030910029205,
    ),
    "overlapping": (
        [1.2, 0.8, 1.9, 1.4, 0.6, 1.1, 1.7, 0.9, 1.3, 1.5],
        [1.6, 2.1, 1.1, 2.4, 1.8],
        -2.1882866756487496,
        6.8026512603295,
        0.06595281192389005,
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_welch_reference_matches_scipy(name):
    a, b, t, df, p = CASES[name]
    result = scipy.stats.ttest_ind(a, b, equal_var=False)
    # scipy now against scipy when the constants were pasted: the same algorithms, another
    # CPU's libm at most (a few ulps per call, some hundred calls): 1e-12 is thousands of ε.
    assert float(result.statistic) == pytest.approx(t, rel=1e-12, abs=0)
    assert float(result.df) == pytest.approx(df, rel=1e-12, abs=0)
    assert float(result.pvalue) == pytest.approx(p, rel=1e-12, abs=0)
