//! Timing of the scripted motions: a minimum-jerk profile (Flash & Hogan 1985), the speed
//! profile of a human point-to-point reach.

/// s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, τ ∈ [0, 1] clamped: 0 → 0, 1 → 1, with zero velocity and
/// acceleration at both ends; the path parameter at normalized time τ.
pub fn minimum_jerk(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
}

/// The parameter at each of `steps` control steps of a motion lasting `steps` steps:
/// s(k / steps) for k = 1..=steps (the motion's start, k = 0, is where the previous one ended).
pub fn minimum_jerk_steps(steps: usize) -> impl Iterator<Item = f64> {
    (1..=steps).map(move |k| minimum_jerk(k as f64 / steps as f64))
}

/// The peak of ds/dτ, at τ = ½: a minimum-jerk motion's top speed over its mean (15/8).
pub const MINIMUM_JERK_PEAK_SPEED: f64 = 1.875;

/// A duration as a whole number of control steps, at least one.
pub fn steps_of(duration_s: f64, control_dt: f64) -> usize {
    ((duration_s / control_dt).round() as usize).max(1)
}

/// b(u) = sin(π u^κ) with κ = ln ½ / ln u_v: a bump that peaks (b = 1) at the via-point's
/// fraction u_v of a motion and vanishes at both ends; u is clamped to [0, 1].
pub fn via_bump(u: f64, via_fraction: f64) -> f64 {
    let kappa = 0.5f64.ln() / via_fraction.ln();
    (std::f64::consts::PI * u.clamp(0.0, 1.0).powf(kappa)).sin()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_jerk_has_its_textbook_values() {
        assert_eq!(minimum_jerk(0.0), 0.0);
        assert_eq!(minimum_jerk(1.0), 1.0);
        assert!((minimum_jerk(0.5) - 0.5).abs() < 1e-15);
        // s(0.25) = 10/64 − 15/256 + 6/1024 = 0.103515625
        assert!((minimum_jerk(0.25) - 0.103_515_625).abs() < 1e-15);
        // Peak speed ds/dτ at τ = ½: 30τ² − 60τ³ + 30τ⁴ = 1.875; central difference.
        let h = 1e-6;
        let speed = (minimum_jerk(0.5 + h) - minimum_jerk(0.5 - h)) / (2.0 * h);
        assert!((speed - MINIMUM_JERK_PEAK_SPEED).abs() < 1e-6, "{speed}");
        // Zero velocity at the ends: s(h) = 10h³ + O(h⁴).
        assert!(minimum_jerk(1e-3) < 1.1e-8);
        let steps: Vec<f64> = minimum_jerk_steps(4).collect();
        assert_eq!(steps.len(), 4);
        assert_eq!(steps[3], 1.0);
    }
}
