//! Numbers with a separate binary exponent, for evaluating a circuit where `f64` would underflow.
//!
//! The probability of evidence can be far below the smallest `f64` (an AND of 400 facts of 0.1 is
//! 1e-400), and conditioning divides by it: in plain floats that quotient loses all precision among the
//! subnormals (1e-315) or becomes 0/0 (1e-330). A [`Scaled`] keeps a mantissa in [0.5, 1) and an `i64`
//! exponent, so products never underflow and a sum aligns its operands' exponents first; the quotient of
//! two scaled numbers is exact to the last bits whatever their size. It is used for answering queries at
//! one point (`coco query`, the REPL); the batch kernel over map cells stays in plain floats, where speed
//! matters and probabilities are not that small.

/// `mantissa * 2^exponent`, the mantissa in [0.5, 1) (or 0 for zero, and the value itself for a NaN or an
/// infinity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scaled {
    mantissa: f64,
    exponent: i64,
}

impl Scaled {
    pub const ZERO: Scaled = Scaled {
        mantissa: 0.0,
        exponent: 0,
    };
    pub const ONE: Scaled = Scaled {
        mantissa: 0.5,
        exponent: 1,
    };

    pub fn new(value: f64) -> Scaled {
        Scaled {
            mantissa: value,
            exponent: 0,
        }
        .normalised()
    }

    fn normalised(self) -> Scaled {
        if self.mantissa == 0.0 || !self.mantissa.is_finite() {
            return Scaled {
                mantissa: self.mantissa,
                exponent: 0,
            };
        }
        let (mantissa, shift) = libm::frexp(self.mantissa);
        Scaled {
            mantissa,
            exponent: self.exponent.saturating_add(i64::from(shift)),
        }
    }

    pub fn is_zero(self) -> bool {
        self.mantissa == 0.0
    }

    pub fn times(self, other: Scaled) -> Scaled {
        Scaled {
            mantissa: self.mantissa * other.mantissa,
            exponent: self.exponent.saturating_add(other.exponent),
        }
        .normalised()
    }

    pub fn plus(self, other: Scaled) -> Scaled {
        if other.is_zero() {
            return self;
        }
        if self.is_zero() {
            return other;
        }
        let (big, small) = if self.exponent >= other.exponent {
            (self, other)
        } else {
            (other, self)
        };
        let gap = big.exponent.saturating_sub(small.exponent);
        // Past 1100 binary places the smaller operand is below the larger one's last bit.
        let aligned = if gap > 1100 {
            0.0
        } else {
            libm::ldexp(small.mantissa, -(gap as i32))
        };
        Scaled {
            mantissa: big.mantissa + aligned,
            exponent: big.exponent,
        }
        .normalised()
    }

    /// The value as a float (0 below the smallest subnormal, infinite above the largest float).
    pub fn to_f64(self) -> f64 {
        let exponent = self.exponent.clamp(-2000, 2000) as i32;
        libm::ldexp(self.mantissa, exponent)
    }

    /// `self / other` as a float: exact for any magnitudes whose quotient is a float; NaN for `x / 0`.
    pub fn ratio(self, other: Scaled) -> f64 {
        if other.is_zero() {
            return f64::NAN;
        }
        let exponent = self
            .exponent
            .saturating_sub(other.exponent)
            .clamp(-2000, 2000) as i32;
        libm::ldexp(self.mantissa / other.mantissa, exponent)
    }
}

#[cfg(test)]
mod tests {
    use super::Scaled;

    /// A product of 400 factors of 0.1 (1e-400, far below f64's range) divided by itself plus a smaller
    /// term: the quotient is what exact arithmetic gives.
    #[test]
    fn products_below_the_float_range_keep_their_precision() {
        let mut tiny = Scaled::ONE;
        for _ in 0..400 {
            tiny = tiny.times(Scaled::new(0.1));
        }
        assert_eq!(tiny.to_f64(), 0.0);
        let half = tiny.times(Scaled::new(0.5));
        let ratio = half.ratio(tiny);
        assert!((ratio - 0.5).abs() < 1e-15, "{ratio}");
        let sum = tiny.plus(half);
        assert!((half.ratio(sum) - 1.0 / 3.0).abs() < 1e-15);
        assert!(tiny.ratio(Scaled::ZERO).is_nan());
    }

    #[test]
    fn agrees_with_floats_in_their_range() {
        let values = [0.0, 1e-300, 0.25, 0.3, 1.0, 7.5];
        for a in values {
            for b in values {
                let (sa, sb) = (Scaled::new(a), Scaled::new(b));
                assert_eq!(sa.times(sb).to_f64(), a * b);
                let sum = sa.plus(sb).to_f64();
                assert!(
                    (sum - (a + b)).abs() <= 1e-15 * (a + b),
                    "{a} + {b} = {sum}"
                );
            }
        }
    }
}
