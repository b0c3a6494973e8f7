//! Scenes: one MJCF file that both engines load (see `studies/scenes/`), and the checks that
//! they agree on it.

pub mod agreement;
pub mod fitness;

pub use agreement::{
    DistanceAgreement, EngineAgreement, NEAR_PAIRS, compare_distances, compare_engines,
    compare_handles, random_configurations,
};
