//! Numeric evaluation of [`Weight`]s for one input row: constants, inputs, and interval probabilities
//! `P(lo < X <= hi)` of continuous distributions.
//!
//! Interval probabilities are computed from whichever tail keeps precision: for a normal variable an
//! interval entirely above the mean is `Q(lo) - Q(hi)` with the upper tail `Q` computed by `erfc` (never
//! `1 - cdf`, which is 0 beyond about 8.3 sigma), an interval below the mean is `Φ(hi) - Φ(lo)`, and one
//! straddling the mean is `1 - Φ(lo) - Q(hi)`. `erfc` is `libm`'s (a port of the musl/FreeBSD routines,
//! accurate to about one ulp over the whole line). The beta distribution uses the regularised incomplete
//! beta function by its continued fraction (modified Lentz), evaluated on the side of the mode where it
//! converges fast, with the other tail by the symmetry `1 - I_x(a, b) = I_{1-x}(b, a)`. Exponential
//! intervals are `S(lo) * (1 - exp(-rate (hi - lo)))` with `expm1`. Results are clamped to `[0, 1]`; an
//! invalid parameter (sigma < 0, NaN input, a missing input column) gives NaN, so missing data stays
//! visible instead of turning into a plausible number.

use super::{Distribution, InputId, Scalar, Weight};

impl Scalar {
    /// The value for one input row (NaN for a missing column).
    pub fn value(&self, inputs: &[f64]) -> f64 {
        match self {
            Scalar::Const(value) => *value,
            Scalar::Input(id) => input(inputs, *id),
        }
    }
}

impl Weight {
    /// The probability of this value for one input row.
    pub fn value(&self, inputs: &[f64]) -> f64 {
        match self {
            Weight::Const(value) => *value,
            Weight::Input(id) => input(inputs, *id),
            Weight::OneMinusInput(id) => 1.0 - input(inputs, *id),
            Weight::Interval { dist, lo, hi } => dist.interval(*lo, *hi, inputs),
        }
    }

    /// Writes this weight for every cell of a chunk: `columns[k]` is input column `k` for these cells (a
    /// missing column or cell reads as NaN). Per cell this is exactly [`Weight::value`], without copying
    /// the cell's inputs into a row.
    pub fn fill(&self, columns: &[&[f64]], out: &mut [f64]) {
        let column = |id: InputId| columns.get(id.0 as usize).copied().unwrap_or(&[]);
        let param = |scalar: Scalar| match scalar {
            Scalar::Const(value) => Param::Const(value),
            Scalar::Input(id) => Param::Column(column(id)),
        };
        match self {
            Weight::Const(value) => out.fill(*value),
            Weight::Input(id) => {
                let values = column(*id);
                for (cell, value) in out.iter_mut().enumerate() {
                    *value = values.get(cell).copied().unwrap_or(f64::NAN);
                }
            }
            Weight::OneMinusInput(id) => {
                let values = column(*id);
                for (cell, value) in out.iter_mut().enumerate() {
                    *value = 1.0 - values.get(cell).copied().unwrap_or(f64::NAN);
                }
            }
            Weight::Interval { dist, lo, hi } => {
                let (a, b) = dist.params();
                dist.fill_interval(*lo, *hi, param(a), param(b), out);
            }
        }
    }

    /// The largest input column this weight reads, if any.
    pub fn max_input(&self) -> Option<InputId> {
        match self {
            Weight::Const(_) => None,
            Weight::Input(id) | Weight::OneMinusInput(id) => Some(*id),
            Weight::Interval { dist, .. } => {
                let (a, b) = dist.params();
                let id = |s: Scalar| match s {
                    Scalar::Input(id) => Some(id),
                    Scalar::Const(_) => None,
                };
                id(a).max(id(b))
            }
        }
    }
}

/// A distribution parameter resolved for a chunk of cells: one constant, or one value per cell.
#[derive(Clone, Copy, Debug)]
enum Param<'a> {
    Const(f64),
    Column(&'a [f64]),
}

impl Param<'_> {
    /// The value in cell `cell` (NaN past the end of a column).
    fn at(self, cell: usize) -> f64 {
        match self {
            Param::Const(value) => value,
            Param::Column(values) => values.get(cell).copied().unwrap_or(f64::NAN),
        }
    }
}

impl Distribution {
    /// The two scalar parameters (the exponential's rate twice).
    pub fn params(&self) -> (Scalar, Scalar) {
        match self {
            Distribution::Normal { mu, sigma } => (*mu, *sigma),
            Distribution::Uniform { lo, hi } => (*lo, *hi),
            Distribution::Beta { a, b } => (*a, *b),
            Distribution::Exponential { rate } => (*rate, *rate),
        }
    }

    /// `P(lo < X <= hi)` for one input row, in `[0, 1]` or NaN for invalid parameters.
    pub fn interval(&self, lo: f64, hi: f64, inputs: &[f64]) -> f64 {
        let (a, b) = self.params();
        let mut out = [0.0];
        self.fill_interval(
            lo,
            hi,
            Param::Const(a.value(inputs)),
            Param::Const(b.value(inputs)),
            &mut out,
        );
        let [p] = out;
        p
    }

    /// Writes `P(lo < X <= hi)` for every cell of a chunk, with the parameters `(a, b)` in the order of
    /// [`Distribution::params`]. Per cell this is exactly [`Distribution::interval`].
    fn fill_interval(&self, lo: f64, hi: f64, a: Param, b: Param, out: &mut [f64]) {
        if lo.is_nan() || hi.is_nan() {
            out.fill(f64::NAN);
            return;
        }
        if hi <= lo {
            out.fill(0.0);
            return;
        }
        match self {
            Distribution::Normal { .. } => {
                fill(out, a, b, |mu, sigma| normal_interval(mu, sigma, lo, hi))
            }
            Distribution::Uniform { .. } => fill(out, a, b, |a, b| uniform_interval(a, b, lo, hi)),
            Distribution::Beta { .. } => fill(out, a, b, |a, b| beta_interval(a, b, lo, hi)),
            Distribution::Exponential { .. } => {
                fill(out, a, b, |rate, _| exponential_interval(rate, lo, hi));
            }
        }
    }
}

/// The tight per-cell loop of [`Distribution::fill_interval`], monomorphised per distribution.
fn fill(out: &mut [f64], a: Param, b: Param, f: impl Fn(f64, f64) -> f64) {
    match (a, b) {
        // Constant parameters: every cell has the same value, computed once.
        (Param::Const(a), Param::Const(b)) => out.fill(f(a, b).clamp(0.0, 1.0)),
        (Param::Column(a), Param::Column(b)) if a.len() >= out.len() && b.len() >= out.len() => {
            for ((value, a), b) in out.iter_mut().zip(a).zip(b) {
                *value = f(*a, *b).clamp(0.0, 1.0);
            }
        }
        _ => {
            for (cell, value) in out.iter_mut().enumerate() {
                *value = f(a.at(cell), b.at(cell)).clamp(0.0, 1.0);
            }
        }
    }
}

fn input(inputs: &[f64], id: InputId) -> f64 {
    inputs.get(id.0 as usize).copied().unwrap_or(f64::NAN)
}

/// The standard normal cdf `Φ(z)`, accurate in the lower tail.
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// The standard normal upper tail `Q(z) = 1 - Φ(z)`, accurate in the upper tail.
pub fn normal_sf(z: f64) -> f64 {
    0.5 * libm::erfc(z / std::f64::consts::SQRT_2)
}

fn normal_interval(mu: f64, sigma: f64, lo: f64, hi: f64) -> f64 {
    if mu.is_nan() || sigma.is_nan() || sigma < 0.0 {
        return f64::NAN;
    }
    if sigma == 0.0 {
        // A point mass at mu.
        return if lo < mu && mu <= hi { 1.0 } else { 0.0 };
    }
    let z_lo = (lo - mu) / sigma;
    let z_hi = (hi - mu) / sigma;
    if z_lo >= 0.0 {
        normal_sf(z_lo) - normal_sf(z_hi)
    } else if z_hi <= 0.0 {
        normal_cdf(z_hi) - normal_cdf(z_lo)
    } else {
        1.0 - normal_cdf(z_lo) - normal_sf(z_hi)
    }
}

fn uniform_interval(a: f64, b: f64, lo: f64, hi: f64) -> f64 {
    if a.is_nan() || b.is_nan() || b < a {
        return f64::NAN;
    }
    if a == b {
        return if lo < a && a <= hi { 1.0 } else { 0.0 };
    }
    let cdf = |x: f64| ((x - a) / (b - a)).clamp(0.0, 1.0);
    cdf(hi) - cdf(lo)
}

fn exponential_interval(rate: f64, lo: f64, hi: f64) -> f64 {
    if rate.is_nan() || rate <= 0.0 {
        return f64::NAN;
    }
    let lo = lo.max(0.0);
    if hi <= lo {
        return 0.0;
    }
    // S(lo) - S(hi) = S(lo) * (1 - exp(-rate (hi - lo))).
    (-rate * lo).exp() * -(-rate * (hi - lo)).exp_m1()
}

fn beta_interval(a: f64, b: f64, lo: f64, hi: f64) -> f64 {
    if a.is_nan() || b.is_nan() || a <= 0.0 || b <= 0.0 {
        return f64::NAN;
    }
    let lo = lo.clamp(0.0, 1.0);
    let hi = hi.clamp(0.0, 1.0);
    if hi <= lo {
        return 0.0;
    }
    let mode = a / (a + b);
    if lo >= mode {
        // Both ends in the upper half: difference of upper tails.
        beta_cdf(b, a, 1.0 - lo) - beta_cdf(b, a, 1.0 - hi)
    } else if hi <= mode {
        beta_cdf(a, b, hi) - beta_cdf(a, b, lo)
    } else {
        1.0 - beta_cdf(a, b, lo) - beta_cdf(b, a, 1.0 - hi)
    }
}

/// The regularised incomplete beta function `I_x(a, b)`.
fn beta_cdf(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    // The continued fraction converges quickly for x < (a + 1) / (a + b + 2); use symmetry otherwise.
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - beta_cdf(b, a, 1.0 - x);
    }
    let ln_prefactor = a * x.ln() + b * (-x).ln_1p() - ln_beta(a, b);
    ln_prefactor.exp() * beta_continued_fraction(a, b, x) / a
}

fn ln_beta(a: f64, b: f64) -> f64 {
    libm::lgamma(a) + libm::lgamma(b) - libm::lgamma(a + b)
}

/// The continued fraction `1 / (1 + d1 / (1 + d2 / (1 + ...)))` of the incomplete beta function, with
/// `d_{2m+1} = -(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1))` and `d_{2m} = m (b - m) x / ((a + 2m - 1)(a + 2m))`,
/// evaluated by the modified Lentz method.
fn beta_continued_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    const EPS: f64 = 1e-16;
    let guard = |v: f64| if v.abs() < TINY { TINY } else { v };
    let mut c = 1.0;
    let mut d = 1.0 / guard(1.0 - (a + b) * x / (a + 1.0));
    let mut result = d;
    for m in 1..1000 {
        let m = f64::from(m);
        let even = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
        d = 1.0 / guard(1.0 + even * d);
        c = guard(1.0 + even / c);
        result *= d * c;
        let odd = -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
        d = 1.0 / guard(1.0 + odd * d);
        c = guard(1.0 + odd / c);
        let step = d * c;
        result *= step;
        if (step - 1.0).abs() < EPS {
            break;
        }
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn normal(mu: f64, sigma: f64, lo: f64, hi: f64) -> f64 {
        let dist = Distribution::Normal {
            mu: Scalar::Const(mu),
            sigma: Scalar::Input(InputId(0)),
        };
        Weight::Interval { dist, lo, hi }.value(&[sigma])
    }

    fn close(actual: f64, expected: f64, rel: f64) -> bool {
        (actual - expected).abs() <= rel * expected.abs()
    }

    #[test]
    fn normal_known_values() {
        assert!(close(
            normal(0.0, 1.0, -1.0, 1.0),
            0.682_689_492_137_085_9,
            1e-15
        ));
        assert!(close(
            normal(2.0, 2.0, 0.0, 4.0),
            0.682_689_492_137_085_9,
            1e-15
        ));
        assert!(close(normal(0.0, 1.0, f64::NEG_INFINITY, 0.0), 0.5, 1e-16));
        assert!(close(
            normal(0.0, 1.0, f64::NEG_INFINITY, f64::INFINITY),
            1.0,
            1e-16
        ));
        // Upper tail at 10 sigma is 7.619853024160527e-24, not 0 (1 - cdf would give 0).
        assert!(close(
            normal(0.0, 1.0, 10.0, f64::INFINITY),
            7.619_853_024_160_527e-24,
            1e-12
        ));
        assert!(close(
            normal(0.0, 1.0, f64::NEG_INFINITY, -10.0),
            7.619_853_024_160_527e-24,
            1e-12
        ));
        assert!(close(normal_cdf(1.0), 0.841_344_746_068_542_9, 1e-15));
        assert_eq!(normal(0.0, 0.0, -1.0, 1.0), 1.0);
        assert!(normal(0.0, -1.0, -1.0, 1.0).is_nan());
        assert!(Weight::Input(InputId(3)).value(&[0.5]).is_nan());
    }

    #[test]
    fn other_distributions_known_values() {
        let uniform = Distribution::Uniform {
            lo: Scalar::Const(0.0),
            hi: Scalar::Const(4.0),
        };
        assert!(close(uniform.interval(1.0, 2.0, &[]), 0.25, 1e-15));
        assert_eq!(uniform.interval(5.0, 6.0, &[]), 0.0);
        let exponential = Distribution::Exponential {
            rate: Scalar::Const(2.0),
        };
        assert!(close(
            exponential.interval(f64::NEG_INFINITY, 1.0, &[]),
            1.0 - (-2.0f64).exp(),
            1e-15
        ));
        assert!(close(
            exponential.interval(10.0, f64::INFINITY, &[]),
            (-20.0f64).exp(),
            1e-14
        ));
        // Beta(2, 3): cdf(x) = 6x^2 - 8x^3 + 3x^4.
        let beta = Distribution::Beta {
            a: Scalar::Const(2.0),
            b: Scalar::Const(3.0),
        };
        let cdf = |x: f64| 6.0 * x * x - 8.0 * x * x * x + 3.0 * x * x * x * x;
        for (lo, hi) in [(0.0, 0.1), (0.2, 0.5), (0.5, 0.9), (0.3, 1.0)] {
            assert!(
                close(beta.interval(lo, hi, &[]), cdf(hi) - cdf(lo), 1e-13),
                "{lo} {hi}"
            );
        }
        let beta_half = Distribution::Beta {
            a: Scalar::Const(0.5),
            b: Scalar::Const(0.5),
        };
        // Arcsine distribution: cdf(x) = 2/pi asin(sqrt x).
        let arcsine = |x: f64| 2.0 / std::f64::consts::PI * x.sqrt().asin();
        assert!(close(
            beta_half.interval(0.1, 0.7, &[]),
            arcsine(0.7) - arcsine(0.1),
            1e-13
        ));
    }
}
