//! The complementary error function, vectorised: `erfc` for a block of lanes at once, and the normal
//! tail `0.5 erfc(|z| / sqrt 2)` that every normal interval probability is made of.
//!
//! The algorithm is branch-free, so that the same arithmetic runs in every lane and LLVM turns the lane
//! loops into SIMD instructions (SSE2 by default, AVX2 or AVX-512 when the kernel is dispatched to them at
//! run time). For `a = |x| < 28`:
//!
//! `erfc(a) = exp(-a^2) * f(a) / (a + 1)`, with `f(a) = (a + 1) exp(a^2) erfc(a)`, a smooth function that
//! goes from 1 at 0 to about 0.6 at infinity, so a fixed number of terms gives the same *relative* accuracy
//! everywhere. `f` is a Chebyshev series in `u = (9a - 28) / (7a + 28)` (the map `t = (a - 4)/(a + 4)`,
//! `[0, 28] -> [-1, 0.75]`, rescaled to `[-1, 1]`), 26 coefficients computed for this file with mpmath at
//! 50 digits (by `bench/erfc_coefficients.py`; the last ones are below 1e-18), summed by Clenshaw's recurrence.
//! `exp(-a^2)` keeps full relative precision in the far tail: `a^2 = hi + lo` exactly (Veltkamp's split),
//! `exp(-hi) = 2^n exp(r)` with `r = -hi - n ln 2` in two parts and a degree-13 Taylor polynomial for
//! `exp(r)`, and the `2^n` applied as two factors so that results down to the subnormals are formed
//! without an overflow of the exponent. For `a >= 28`, `erfc(a)` is below the smallest subnormal and is 0;
//! for negative `x`, `erfc(x) = 2 - erfc(-x)`. NaN stays NaN.
//!
//! Accuracy: the sweep test below compares it with libm's `erfc` (the scalar path's) at 3.5 million points
//! of `[-7, 28]` and the special values: at most 8e-16 relative where the result is a normal number.
//! Why this and not `wide` or libm: `docs/notes/batch.md`.

/// Lanes per block: enough independent Clenshaw chains for the out-of-order core to hide their latency
/// (each step waits for a multiply, an add and a subtract of the step before). 32 lanes are four AVX-512
/// or eight AVX2 vectors; measured on the testbed's 1.44 M cells, one core: 8 lanes 12.5 ms, 16 lanes
/// 11.9 ms, 32 lanes 10.2 ms (AVX2) and 9.2 ms (AVX-512) for the normal groups.
pub const LANES: usize = 32;

/// From here on `erfc` is 0 in f64 (libm's cut-off too).
const A_MAX: f64 = 28.0;

/// Chebyshev coefficients of `f(a) = (a + 1) exp(a^2) erfc(a)` in `u = (9a - 28) / (7a + 28)`.
const F_CHEBYSHEV: [f64; 26] = [
    0.7560043885827696,
    -0.2103815502543336,
    0.04070049889282933,
    0.00021684735576760658,
    -0.004069177626447925,
    0.0020015615473286293,
    -0.0006279397072708322,
    0.00014426149369063814,
    -2.410435834422046e-05,
    2.545819001652185e-06,
    -4.282123013495071e-08,
    -3.757855493381895e-08,
    5.639261985678277e-09,
    9.027363539908233e-11,
    -1.2254276775851348e-10,
    8.234793599995696e-12,
    2.1168622434138608e-12,
    -3.1000029679409615e-13,
    -3.560584703328615e-14,
    8.848517407152403e-15,
    6.668455510730066e-16,
    -2.4049635046418354e-16,
    -1.593033003896981e-17,
    6.5659423760734584e-18,
    5.051607385729871e-19,
    -1.8007659820647384e-19,
];

/// `1 / k!` for `k = 0..=13`.
const INVERSE_FACTORIAL: [f64; 14] = [
    1.0,
    1.0,
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// `1.5 * 2^52`: adding it rounds a float of magnitude below 2^51 to an integer held in the low mantissa bits.
const SHIFTER: f64 = 6_755_399_441_055_744.0;
/// ln 2 split so that `n * LN2_HI` is exact for `|n| < 2^21`.
const LN2_HI: f64 = 0.693_147_180_369_123_8;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// `2^27 + 1`, Veltkamp's splitting constant for f64.
const SPLIT: f64 = 134_217_729.0;

/// `2^n` for an integral `n` in `[-1022, 1023]`, built from the exponent bits (no float-to-int conversion,
/// which SSE2 lacks for f64 lanes): after adding [`SHIFTER`], the low 12 mantissa bits hold `n mod 4096`.
#[inline(always)]
fn power_of_two(n: f64) -> f64 {
    f64::from_bits((n + SHIFTER).to_bits().wrapping_add(1023) << 52)
}

/// `erfc(x)` for every lane.
#[inline(always)]
pub fn erfc_lanes<const L: usize>(x: &[f64; L]) -> [f64; L] {
    let mut a = [0.0; L];
    let mut result = [0.0; L];
    for lane in 0..L {
        a[lane] = x[lane].abs();
    }
    // A block far in the tails (the usual case away from the features of a map) needs no series.
    if a.iter().all(|a| *a >= A_MAX) {
        for lane in 0..L {
            result[lane] = if x[lane] < 0.0 { 2.0 } else { 0.0 };
        }
        return result;
    }
    let mut exp_part = [0.0; L];
    let mut n = [0.0; L];
    for lane in 0..L {
        let a = a[lane];
        let hi = a * a;
        let c = a * SPLIT;
        let a_hi = c - (c - a);
        let a_lo = a - a_hi;
        let lo = ((a_hi * a_hi - hi) + 2.0 * a_hi * a_lo) + a_lo * a_lo;
        let n_lane = (-hi * std::f64::consts::LOG2_E + SHIFTER) - SHIFTER;
        let r = (-hi - n_lane * LN2_HI) - n_lane * LN2_LO;
        let mut p = INVERSE_FACTORIAL[13];
        for k in (0..13).rev() {
            p = p * r + INVERSE_FACTORIAL[k];
        }
        // exp(-hi - lo) = exp(-hi) (1 - lo) to far below an ulp, since |lo| < 2^-52 hi.
        exp_part[lane] = p * (1.0 - lo);
        n[lane] = n_lane;
    }
    let mut u = [0.0; L];
    for lane in 0..L {
        u[lane] = (9.0 * a[lane] - 28.0) / (7.0 * a[lane] + 28.0);
    }
    let mut b1 = [0.0; L];
    let mut b2 = [0.0; L];
    for coefficient in F_CHEBYSHEV.iter().skip(1).rev() {
        for lane in 0..L {
            let b0 = coefficient + (u[lane] + u[lane]) * b1[lane] - b2[lane];
            b2[lane] = b1[lane];
            b1[lane] = b0;
        }
    }
    for lane in 0..L {
        let f = F_CHEBYSHEV[0] + u[lane] * b1[lane] - b2[lane];
        let n_half = (n[lane] * 0.5 - 0.25 + SHIFTER) - SHIFTER;
        let scale_1 = power_of_two(n_half);
        let scale_2 = power_of_two(n[lane] - n_half);
        let tail = ((exp_part[lane] * (f / (a[lane] + 1.0))) * scale_1) * scale_2;
        let tail = if a[lane] >= A_MAX { 0.0 } else { tail };
        result[lane] = if x[lane] < 0.0 { 2.0 - tail } else { tail };
    }
    result
}

/// `erfc` of every value, in place (the sweep test's way through the block path).
#[cfg(test)]
fn erfc_slice_in_place(values: &mut [f64]) {
    let mut blocks = values.chunks_exact_mut(LANES);
    for block in &mut blocks {
        let mut lanes = [0.0; LANES];
        lanes.copy_from_slice(block);
        block.copy_from_slice(&erfc_lanes(&lanes));
    }
    for value in blocks.into_remainder() {
        let [result] = erfc_lanes(&[*value]);
        *value = result;
    }
}

/// The normal tail `0.5 erfc(|z| / sqrt 2)` of every `z`, into `tail` (as long as `z`), in one pass of
/// lane blocks: the same operations as `|z| / sqrt 2`, `erfc` by blocks of [`LANES`] and `* 0.5` in turn.
#[inline(always)]
pub fn normal_tail_slice(z: &[f64], tail: &mut [f64]) {
    let mut z_blocks = z.chunks_exact(LANES);
    let mut tail_blocks = tail.chunks_exact_mut(LANES);
    for (z_block, tail_block) in (&mut z_blocks).zip(&mut tail_blocks) {
        let mut lanes = [0.0; LANES];
        for (lane, z) in lanes.iter_mut().zip(z_block) {
            *lane = z.abs() / std::f64::consts::SQRT_2;
        }
        for (tail, value) in tail_block.iter_mut().zip(erfc_lanes(&lanes)) {
            *tail = value * 0.5;
        }
    }
    for (tail, z) in tail_blocks
        .into_remainder()
        .iter_mut()
        .zip(z_blocks.remainder())
    {
        let [value] = erfc_lanes(&[z.abs() / std::f64::consts::SQRT_2]);
        *tail = value * 0.5;
    }
}

/// `erfc(x)` for one value, through the same lane arithmetic (bit for bit what a block gives).
pub fn erfc(x: f64) -> f64 {
    let [value] = erfc_lanes(&[x]);
    value
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative difference, or absolute below the normal range (subnormal results carry fewer digits).
    fn difference(actual: f64, expected: f64) -> f64 {
        if expected.abs() >= f64::MIN_POSITIVE {
            ((actual - expected) / expected).abs()
        } else {
            (actual - expected).abs() / f64::MIN_POSITIVE
        }
    }

    #[test]
    fn agrees_with_libm_over_the_whole_line_to_1e_15() {
        // A dense sweep of [-7, 28] with an irregular step (so no grid of special points is favoured),
        // through the block path, plus every power of two from tiny to huge in both signs.
        let mut xs = Vec::new();
        let mut x = -7.0;
        let mut step_idx = 0u64;
        while x < 28.5 {
            xs.push(x);
            step_idx += 1;
            x += 1.0e-5 * (1.0 + 0.01 * (step_idx % 7) as f64);
        }
        for exponent in -1074..1024 {
            let power = 2f64.powi(exponent);
            xs.extend([power, -power, power * 1.5, -power * 1.5]);
        }
        let mut out = xs.clone();
        erfc_slice_in_place(&mut out);
        let mut worst = (0.0, 0.0);
        for (&x, &actual) in xs.iter().zip(&out) {
            let expected = libm::erfc(x);
            let difference = difference(actual, expected);
            if difference > worst.0 {
                worst = (difference, x);
            }
            assert!(
                difference <= 1.0e-15,
                "erfc({x:e}) = {actual:e}, libm {expected:e}"
            );
        }
        println!("worst relative difference {:e} at {}", worst.0, worst.1);
        assert!(xs.len() > 3_000_000);
    }

    #[test]
    fn the_fused_normal_tail_is_the_composition_bit_for_bit() {
        // A length that leaves a remainder after the blocks, z of both signs, the tails, NaN and infinities.
        let mut z: Vec<f64> = (0..10_007)
            .map(|k| (k as f64 - 5_000.0) * 0.0123 * (1.0 + 0.001 * (k % 13) as f64))
            .collect();
        z.extend([
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            40.0,
            -40.0,
        ]);
        let mut tail = vec![0.0; z.len()];
        normal_tail_slice(&z, &mut tail);
        let mut composed: Vec<f64> = z
            .iter()
            .map(|z| z.abs() / std::f64::consts::SQRT_2)
            .collect();
        erfc_slice_in_place(&mut composed);
        // (A NaN's sign bit is whatever the instruction set leaves; NaN-ness is what must agree.)
        for ((z, tail), composed) in z.iter().zip(&tail).zip(&composed) {
            if tail.is_nan() {
                assert!(composed.is_nan(), "z = {z}");
            } else {
                assert_eq!(tail.to_bits(), (composed * 0.5).to_bits(), "z = {z}");
            }
        }
    }

    #[test]
    fn special_values_and_single_lanes() {
        assert!(erfc(f64::NAN).is_nan());
        assert_eq!(erfc(f64::INFINITY), 0.0);
        assert_eq!(erfc(f64::NEG_INFINITY), 2.0);
        assert_eq!(erfc(28.0), 0.0);
        assert_eq!(erfc(-30.0), 2.0);
        assert!((erfc(0.0) - 1.0).abs() <= f64::EPSILON);
        // A known value from the tables: erfc(1) = 0.157299207050285130658...
        assert!(difference(erfc(1.0), 0.157_299_207_050_285_13) < 1e-15);
        // erfc(10) = 2.088487583762544757e-45.
        assert!(difference(erfc(10.0), 2.088_487_583_762_545e-45) < 1e-15);
        // A block mixing the tails, NaN and ordinary values gives each lane what it gives alone.
        let mut block = [0.0; LANES];
        for (lane, value) in block.iter_mut().enumerate() {
            *value = [30.0, -0.5, f64::NAN, 3.25][lane % 4] * (1.0 + lane as f64 * 0.01);
        }
        let together = erfc_lanes(&block);
        for (x, value) in block.iter().zip(together) {
            assert_eq!(erfc(*x).to_bits(), value.to_bits(), "{x}");
        }
    }
}
