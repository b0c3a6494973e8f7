//! `legible bench`: peers run side by side in one process on the same problem, printed as a
//! table of medians and ratios (never a timed test: this machine is shared).

pub mod diffusion;
pub mod oracle;
pub mod peak;
pub mod training;
