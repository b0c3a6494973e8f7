//! Welch's two-sided t-test for two samples with unequal variances (as
//! `scipy.stats.ttest_ind(a, b, equal_var=False)`).

use statrs::distribution::{ContinuousCDF, StudentsT};

use super::summary::{mean, sample_std};

/// Welch's t statistic, Welch–Satterthwaite degrees of freedom and two-sided p-value.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TTest {
    pub t: f64,
    pub df: f64,
    pub p: f64,
}

/// Welch's test of mean(a) = mean(b), with s² the sample variances:
///
/// ```text
/// t  = (ā − b̄) / √(s_a²/n_a + s_b²/n_b)
/// df = (s_a²/n_a + s_b²/n_b)² / ((s_a²/n_a)²/(n_a − 1) + (s_b²/n_b)²/(n_b − 1))
/// p  = 2 · P(T_df > |t|)          (Student's t with fractional df, statrs)
/// ```
///
/// `None` when either sample has fewer than 2 values or both have zero variance (t is then
/// undefined; scipy returns NaN), or the data are not finite.
pub fn welch_t_test(a: &[f64], b: &[f64]) -> Option<TTest> {
    let (mean_a, mean_b) = (mean(a)?, mean(b)?);
    let spread_a = sample_std(a)?.powi(2) / a.len() as f64;
    let spread_b = sample_std(b)?.powi(2) / b.len() as f64;
    let spread = spread_a + spread_b;
    if !(spread > 0.0 && spread.is_finite()) {
        return None;
    }
    let t = (mean_a - mean_b) / spread.sqrt();
    let df = spread.powi(2)
        / (spread_a.powi(2) / (a.len() - 1) as f64 + spread_b.powi(2) / (b.len() - 1) as f64);
    let distribution = StudentsT::new(0.0, 1.0, df).ok()?;
    let p = 2.0 * distribution.sf(t.abs());
    t.is_finite().then_some(TTest { t, df, p })
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference values from scipy 1.17.1 (also checked by python/test_stats_reference.py):
    //
    //     import scipy.stats
    //     cases = {
    //         "separated": ([0.68, 0.91, 0.45, 0.77, 0.83, 0.59, 0.72, 0.94],
    //                       [0.41, 0.55, 0.38, 0.62, 0.29, 0.47]),
    //         "overlapping": ([1.2, 0.8, 1.9, 1.4, 0.6, 1.1, 1.7, 0.9, 1.3, 1.5],
    //                         [1.6, 2.1, 1.1, 2.4, 1.8]),
    //     }
    //     for name, (a, b) in cases.items():
    //         r = scipy.stats.ttest_ind(a, b, equal_var=False)
    //         print(name, repr(float(r.statistic)), repr(float(r.df)), repr(float(r.pvalue)))
    //
    // separated 3.733644626657403 11.999678357617883 0.0028550030910029205
    // overlapping -2.1882866756487496 6.8026512603295 0.06595281192389005
    const SEPARATED_A: [f64; 8] = [0.68, 0.91, 0.45, 0.77, 0.83, 0.59, 0.72, 0.94];
    const SEPARATED_B: [f64; 6] = [0.41, 0.55, 0.38, 0.62, 0.29, 0.47];
    const OVERLAPPING_A: [f64; 10] = [1.2, 0.8, 1.9, 1.4, 0.6, 1.1, 1.7, 0.9, 1.3, 1.5];
    const OVERLAPPING_B: [f64; 5] = [1.6, 2.1, 1.1, 2.4, 1.8];

    /// 1e-9 of the value: statrs's regularized incomplete beta (Lentz's continued fraction to
    /// ε/2, at most 140 terms, after a ln Γ prefactor) and scipy's Boost `ibeta` are two
    /// algorithms, each good to about 1e-14; t and df are a dozen operations on ≤ 10 values.
    /// The pooled-variance t-test, the wrong formula, is off by 5 % in t and 37–46 % in p here.
    fn assert_close(actual: f64, expected: f64) {
        assert!(
            (actual - expected).abs() <= 1e-9 * expected.abs(),
            "{actual} vs scipy {expected}"
        );
    }

    #[test]
    fn matches_scipy_when_means_differ() {
        let test = welch_t_test(&SEPARATED_A, &SEPARATED_B).unwrap();
        assert_close(test.t, 3.733644626657403);
        assert_close(test.df, 11.999678357617883);
        assert_close(test.p, 0.0028550030910029205);
    }

    #[test]
    fn matches_scipy_with_negative_t_and_fractional_df() {
        let test = welch_t_test(&OVERLAPPING_A, &OVERLAPPING_B).unwrap();
        assert_close(test.t, -2.1882866756487496);
        assert_close(test.df, 6.8026512603295);
        assert_close(test.p, 0.06595281192389005);
        // Two-sided: swapping the samples flips t, keeps df and p.
        let swapped = welch_t_test(&OVERLAPPING_B, &OVERLAPPING_A).unwrap();
        assert_close(swapped.t, 2.1882866756487496);
        assert_close(swapped.p, test.p);
    }

    #[test]
    fn undefined_tests_are_none() {
        assert_eq!(welch_t_test(&[1.0], &[1.0, 2.0]), None);
        assert_eq!(welch_t_test(&[1.0, 1.0], &[2.0, 2.0, 2.0]), None);
        assert_eq!(welch_t_test(&[1.0, f64::NAN], &[2.0, 3.0]), None);
        // One constant sample is fine: df = n_b − 1 = 2, t = (1 − 3) / √(1/3).
        let one_constant = welch_t_test(&[1.0, 1.0], &[2.0, 3.0, 4.0]).unwrap();
        assert_close(one_constant.df, 2.0);
        assert_close(one_constant.t, -2.0 * 3f64.sqrt());
    }
}
