//! The paper's published numbers of the selective-interaction task (Tables I and II, its
//! Franka Kitchen columns) and which of our arms each row corresponds to.

use crate::arms::LEGIBILITY_DIFFUSER_TUNED;
use crate::report::{C_BET, DATASET, DIFFUSION_POLICY, IBC, LEGIBILITY_DIFFUSER, ORACLE};

/// A row of the paper's Tables I and II, selective-interaction (Franka Kitchen) columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KitchenPaperRow {
    pub method: &'static str,
    /// Table I, Easy / Medium / Hard: Eq. 9 legibility (mean, std).
    pub legibility: [(f64, f64); 3],
    /// Table II, Easy / Medium / Hard: g*'s objects done (mean, std); `None` where the table
    /// has no such row.
    pub objects_done: Option<[(f64, f64); 3]>,
}

/// The paper's difficulties, in its columns' order.
pub const KITCHEN_DIFFICULTIES: [&str; 3] = ["easy", "medium", "hard"];

// Transcribed from the paper, Tables I and II, columns Selective Interaction Easy / Medium /
// Hard. The kitchen's "Oracle" is "an agent whose first interaction is with o*": our `oracle`.
const KITCHEN_ROWS: [(&str, KitchenPaperRow); 6] = [
    (
        IBC,
        KitchenPaperRow {
            method: "IBC",
            legibility: [(0.0, 0.0), (0.0, 0.0), (0.0, 0.0)],
            objects_done: Some([(0.02, 0.14), (0.04, 0.20), (0.0, 0.0)]),
        },
    ),
    (
        C_BET,
        KitchenPaperRow {
            method: "c-BeT",
            legibility: [(0.57, 0.38), (0.02, 0.08), (0.11, 0.14)],
            objects_done: Some([(1.1, 0.83), (0.44, 1.02), (2.22, 1.77)]),
        },
    ),
    (
        DIFFUSION_POLICY,
        KitchenPaperRow {
            method: "Diffusion Policy",
            legibility: [(0.67, 0.34), (0.39, 0.15), (0.22, 0.12)],
            objects_done: Some([(3.32, 0.97), (3.54, 0.61), (3.86, 0.45)]),
        },
    ),
    (
        LEGIBILITY_DIFFUSER,
        KitchenPaperRow {
            method: "Legibility Diffuser",
            legibility: [(0.86, 0.03), (0.55, 0.09), (0.26, 0.08)],
            objects_done: Some([(4.00, 0.35), (3.48, 0.78), (3.90, 0.36)]),
        },
    ),
    (
        ORACLE,
        KitchenPaperRow {
            method: "Classical Legibility (Oracle)",
            legibility: [(0.83, 0.01), (0.78, 0.05), (0.73, 0.01)],
            objects_done: None,
        },
    ),
    (
        DATASET,
        KitchenPaperRow {
            method: "Dataset",
            legibility: [(0.60, 0.37), (0.42, 0.26), (0.26, 0.11)],
            objects_done: None,
        },
    ),
];

/// The paper's kitchen row for our arm `arm`; `None` for arms it does not have
/// (`dataset-best`, which is block reach's oracle). The tuned Legibility Diffuser row is
/// compared with the paper's Legibility Diffuser.
pub fn kitchen_paper_row(arm: &str) -> Option<KitchenPaperRow> {
    let (name, method) = match arm {
        LEGIBILITY_DIFFUSER_TUNED => (
            LEGIBILITY_DIFFUSER,
            Some("Legibility Diffuser (our w, α, γ)"),
        ),
        _ => (arm, None),
    };
    KITCHEN_ROWS
        .iter()
        .find(|(row_arm, _)| *row_arm == name)
        .map(|(_, row)| KitchenPaperRow {
            method: method.unwrap_or(row.method),
            ..*row
        })
}
