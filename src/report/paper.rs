//! The paper's published block-reach numbers (Bronars, Cheng, Xu, *Legibility Diffuser*; the
//! text in `reference/legibility-diffuser-paper.txt`) and the arm of ours each row corresponds
//! to.
//!
//! Block reach compares with the "Block Reach / Sim" column ([`paper_row`]), the kitchen with
//! the three selective-interaction columns ([`kitchen_paper_row`]); the real-robot column is
//! no task of ours.

use super::{C_BET, DATASET, DATASET_BEST, DIFFUSION_POLICY, IBC, LEGIBILITY_DIFFUSER, ORACLE};

/// A row of the paper's Tables I and II.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRow {
    /// The row's name as the paper prints it.
    pub method: &'static str,
    /// Table I, block reach (sim): normalized Eq. 8 legibility, (mean, std) over 50 seeds.
    pub legibility: Option<(f64, f64)>,
    /// Table II, block reach (sim): success rate over 50 seeds, as a fraction; `None` where the
    /// table has no such row.
    pub success_rate: Option<f64>,
}

// Transcribed from the paper, Table I ("Legibility scores ... averaged over 50 seeds") and
// Table II ("Success rate ..."), column Block Reach / Sim:
//
//     Table I                        Table II
//     IBC [8]                 .58 ± .13      .92
//     c-BeT [9]               .60 ± .21      .98
//     Diffusion Policy [10]   .77 ± .29      1
//     Legibility Diffuser    1.14 ± .15      1
//     Oracle                  1.0 ± 0.0      (no row)
//     Dataset                 .45 ± .23      (no row)
//
// The paper's "Oracle" is Classical Legibility: for block reach, "an agent that imitates the
// most legible trajectory in the training dataset", our `dataset-best`. Our `oracle` (the
// optimizer) has no counterpart.
const ROWS: [(&str, PaperRow); 6] = [
    (
        IBC,
        PaperRow {
            method: "IBC",
            legibility: Some((0.58, 0.13)),
            success_rate: Some(0.92),
        },
    ),
    (
        C_BET,
        PaperRow {
            method: "c-BeT",
            legibility: Some((0.60, 0.21)),
            success_rate: Some(0.98),
        },
    ),
    (
        DIFFUSION_POLICY,
        PaperRow {
            method: "Diffusion Policy",
            legibility: Some((0.77, 0.29)),
            success_rate: Some(1.0),
        },
    ),
    (
        LEGIBILITY_DIFFUSER,
        PaperRow {
            method: "Legibility Diffuser",
            legibility: Some((1.14, 0.15)),
            success_rate: Some(1.0),
        },
    ),
    (
        DATASET_BEST,
        PaperRow {
            method: "Classical Legibility (Oracle)",
            legibility: Some((1.0, 0.0)),
            success_rate: None,
        },
    ),
    (
        DATASET,
        PaperRow {
            method: "Dataset",
            legibility: Some((0.45, 0.23)),
            success_rate: None,
        },
    ),
];

/// The paper's row for our arm `arm`; `None` for arms the paper does not have (the oracle).
pub fn paper_row(arm: &str) -> Option<PaperRow> {
    ROWS.iter()
        .find(|(name, _)| *name == arm)
        .map(|(_, row)| *row)
}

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
/// (`dataset-best`, which is block reach's oracle).
pub fn kitchen_paper_row(arm: &str) -> Option<KitchenPaperRow> {
    KITCHEN_ROWS
        .iter()
        .find(|(name, _)| *name == arm)
        .map(|(_, row)| *row)
}
