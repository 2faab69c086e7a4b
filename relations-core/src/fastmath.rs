//! The two library functions generated forms call on every evaluation, made cheap: `atan2`
//! (the arc progress of traversals; the C library's took two fifths of `circle_traversal`'s
//! time) and `wrap_angle`. Both are used alike by generated code and the compiled-program
//! interpreter; the reference evaluator keeps the standard library's, so the agreement tests
//! compare the two.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};

/// tan(π/8): beyond it the argument is reduced about π/4.
const TAN_PI_8: f64 = 0.414_213_562_373_095_03;

/// atan(s) = s + s·z·P(z), z = s², |s| ≤ tan(π/8); P's coefficients, lowest first, from
/// `scripts/atan_coefficients.py` (relative error of the polynomial 3.7e-17).
const ATAN: [f64; 10] = [
    -0.3333333333333001,
    0.19999999999062132,
    -0.14285714193373011,
    0.11111106585838057,
    -0.0909078100448785,
    0.07690050350453657,
    -0.06640978676645641,
    0.05691851840917154,
    -0.04357253738852811,
    0.02123880364848641,
];

/// The angle of (x, y), as `f64::atan2` (within two units in the last place), for finite
/// nonzero inputs; zeros, infinities and NaN take the library's path, so every IEEE case is
/// the library's. One division and an Estrin-scheme polynomial, no table.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let steep = ay > ax;
    let (small, large) = if steep { (ax, ay) } else { (ay, ax) };
    if !(large > 0.0 && large < f64::INFINITY) || small.is_nan() {
        return library_atan2(y, x);
    }
    // atan(u/v) = π/4 + atan((u − v)/(u + v)) keeps the argument within tan(π/8). The operands
    // are chosen before the one division, which otherwise is computed on both branches.
    let near = small <= large * TAN_PI_8;
    let (num, den) = if near {
        (small, large)
    } else {
        (small - large, small + large)
    };
    let s = num / den;
    let z = s * s;
    let (z2, z4) = (z * z, z * z * z * z);
    let c = &ATAN;
    let low = (c[0] + c[1] * z) + (c[2] + c[3] * z) * z2;
    let high = (c[4] + c[5] * z) + (c[6] + c[7] * z) * z2;
    let p = low + high * z4 + (c[8] + c[9] * z) * (z4 * z4);
    let t = s + s * z * p;
    let octant = if near { t } else { FRAC_PI_4 + t };
    let quadrant = if steep { FRAC_PI_2 - octant } else { octant };
    let half = if x.is_sign_negative() {
        PI - quadrant
    } else {
        quadrant
    };
    half.copysign(y)
}

/// The library's `atan2`, out of line: the rare inputs that take it do not cost the common
/// path register spills around a call.
#[cold]
#[inline(never)]
fn library_atan2(y: f64, x: f64) -> f64 {
    y.atan2(x)
}

/// `a` shifted by a whole number of turns into (−π, π] (ties at ±π round away from zero).
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    // Whole turns, rounded half away from zero as `f64::round` does; the cast truncates in
    // one instruction, where `round` is a library call on x86-64 without SSE4.1. NaN casts
    // to 0 and so stays NaN; no finite angle a form meets saturates.
    let turns = a * (1.0 / TAU);
    let whole = (turns + 0.5f64.copysign(turns)) as i64 as f64;
    a - TAU * whole
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Sampler;

    #[test]
    fn atan2_agrees_with_the_library_everywhere() {
        let mut rng = Sampler::new(7);
        let mut worst = 0f64;
        for i in 0..400_000 {
            // Magnitudes over many decades, every quadrant, and the octant boundaries.
            let scale = 10f64.powi(i % 13 - 6);
            let (y, x) = (rng.uniform(-1.0, 1.0) * scale, rng.uniform(-1.0, 1.0));
            let (y, x) = if i % 7 == 0 {
                (x * TAN_PI_8, x)
            } else {
                (y, x)
            };
            let want = y.atan2(x);
            let got = atan2(y, x);
            worst = worst.max((got - want).abs() / want.abs().max(f64::MIN_POSITIVE));
        }
        assert!(worst < 4.5e-16, "largest relative difference {worst:e}");
        for (y, x) in [
            (0.0, 0.0),
            (-0.0, 0.0),
            (0.0, -0.0),
            (-0.0, -0.0),
            (1.0, 0.0),
            (1.0, -0.0),
            (-0.0, -1.0),
            (0.0, -1.0),
            (f64::INFINITY, 1.0),
            (1.0, f64::NEG_INFINITY),
            (f64::NAN, 1.0),
            (1.0, f64::NAN),
            (1e-310, 1.0),
            (1.0, 1e-310),
        ] {
            let (got, want) = (atan2(y, x), y.atan2(x));
            assert!(
                got.to_bits() == want.to_bits() || (got - want).abs() < 1e-300,
                "atan2({y}, {x}) = {got}, library {want}"
            );
        }
    }

    #[test]
    fn wrapping_keeps_angles_within_half_a_turn() {
        for a in [
            -7.0,
            -PI - 1e-9,
            -1.0,
            0.0,
            1.0,
            PI - 1e-9,
            4.0,
            10.0,
            100.0,
        ] {
            let w = wrap_angle(a);
            assert!(w.abs() <= PI, "{a} → {w}");
            assert!(((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-12);
        }
        assert!(wrap_angle(f64::NAN).is_nan());
    }
}
