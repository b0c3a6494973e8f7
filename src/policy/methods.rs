//! The registry of learned methods ([`METHODS`]) that the study, `legible train --method`,
//! `legible evaluate` and the quick profile read. To add a method: its module implementing
//! [`LearnedMethod`], its arms in `crate::arms`, and one entry here.

use super::baselines::{C_BET, IBC};
use super::diffusion::DIFFUSION;
use super::method::LearnedMethod;
use crate::arms::Arm;

/// Every learned method, in the order the study trains them.
pub static METHODS: [&dyn LearnedMethod; 3] = [&IBC, &C_BET, &DIFFUSION];

/// The method whose checkpoint `arm` samples (`None`: an arm that is not learned).
pub fn method_of(arm: &Arm) -> Option<&'static dyn LearnedMethod> {
    METHODS
        .iter()
        .copied()
        .find(|method| method.arms().contains(&arm.name))
}

/// The method called `name` (`legible train --method`); an error lists the names there are.
pub fn method_named(name: &str) -> Result<&'static dyn LearnedMethod, String> {
    METHODS
        .iter()
        .copied()
        .find(|method| method.name() == name)
        .ok_or_else(|| {
            format!(
                "no learned method `{name}`: the methods are {}",
                method_names().join(", ")
            )
        })
}

/// The methods' names, in [`METHODS`]' order.
pub fn method_names() -> Vec<&'static str> {
    METHODS.iter().map(|method| method.name()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_learned_arm_has_exactly_one_method_and_every_method_arm_is_an_arm() {
        for arm in &crate::arms::ARMS {
            let owners = METHODS
                .iter()
                .filter(|method| method.arms().contains(&arm.name))
                .count();
            assert_eq!(owners, usize::from(arm.is_learned()), "{}", arm.name);
        }
        for method in METHODS {
            for name in method.arms() {
                assert!(crate::arms::arm(name).is_some(), "{name}");
            }
        }
        let stages: Vec<&str> = METHODS.iter().map(|method| method.stage()).collect();
        assert_eq!(stages, ["train-ibc", "train-c-bet", "train"]);
    }

    #[test]
    fn an_unknown_method_is_refused_naming_the_methods() {
        assert_eq!(method_named("ibc").map(|m| m.section()), Ok("ibc"));
        assert_eq!(
            method_named("diffusion").map(|m| m.section()),
            Ok("training")
        );
        assert_eq!(
            method_named("bc").map(|m| m.name()),
            Err("no learned method `bc`: the methods are ibc, c-bet, diffusion".into())
        );
    }
}
