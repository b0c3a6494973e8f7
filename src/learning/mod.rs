//! The learning machinery every learned method shares (the diffusion network of
//! `crate::diffusion`, IBC and C-BeT of `crate::baselines`): named parameters, AdamW and its
//! schedules, the normalizer, seeded random streams, the demos' training windows, the
//! checkpoint file (checksummed, written atomically) and the one resume path ([`resume`]).

pub mod checkpoint;
pub mod data;
pub mod error;
pub mod layers;
pub mod normalizer;
pub mod optim;
pub mod parameters;
pub mod random;
pub mod resume;

pub use checkpoint::{DatasetRecord, TensorFile};
pub use error::LearningError;
pub use normalizer::{MinMax, Normalizer};
pub use resume::{TrainOptions, TrainingReport, device};
