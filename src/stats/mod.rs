//! Statistics over seeds and episodes, on statrs: mean ± sample standard deviation, success
//! rate, a 95% percentile bootstrap interval of the mean, and Welch's two-sided t-test of one
//! arm against another.
//!
//! Too little data is a value, not a panic: functions return `None` where a statistic is
//! undefined (documented on each).

pub mod summary;
pub mod welch;

pub use summary::{
    Summary, bootstrap_mean_ci95, mean, median, sample_std, success_rate, summarize,
};
pub use welch::{TTest, welch_t_test};
