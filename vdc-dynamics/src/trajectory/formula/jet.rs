//! Second-order jets: a value together with its first and second derivative in `t`.
//!
//! Evaluating a formula on jets instead of plain numbers carries the derivatives along with every
//! operation (forward-mode differentiation), so `q`, `q̇` and `q̈` come out of one pass over the
//! program, in time linear in its length — no symbolic derivative is ever built.
//!
//! Each rule below is the product or chain rule truncated after the second derivative:
//! for `w = f(u)`, `ẇ = f′(u)·u̇` and `ẅ = f″(u)·u̇² + f′(u)·ü`.

use super::{BinaryOp, Function};

/// `(value, d/dt, d²/dt²)` of one intermediate result.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct Jet {
    pub(crate) value: f64,
    pub(crate) first: f64,
    pub(crate) second: f64,
}

/// `factor · derivative`, where a derivative of exactly zero contributes exactly zero: the inner
/// function does not move, so an infinite outer slope (`sqrt` at 0) must not turn it into NaN.
#[inline(always)]
fn times(factor: f64, derivative: f64) -> f64 {
    if derivative == 0.0 {
        0.0
    } else {
        factor * derivative
    }
}

impl Jet {
    /// A number that does not depend on `t`.
    pub(crate) const fn constant(value: f64) -> Self {
        Self {
            value,
            first: 0.0,
            second: 0.0,
        }
    }

    /// The variable itself: `t`, `ṫ = 1`, `ẗ = 0`.
    pub(crate) const fn time(t: f64) -> Self {
        Self {
            value: t,
            first: 1.0,
            second: 0.0,
        }
    }

    pub(crate) fn negate(self) -> Self {
        Self {
            value: -self.value,
            first: -self.first,
            second: -self.second,
        }
    }

    /// `f(u)` from `f(u)`, `f′(u)` and `f″(u)`: `ẇ = f′·u̇`, `ẅ = f″·u̇² + f′·ü`.
    #[inline(always)]
    fn chain(self, value: f64, slope: f64, curvature: f64) -> Self {
        Self {
            value,
            first: times(slope, self.first),
            second: times(curvature, self.first * self.first) + times(slope, self.second),
        }
    }

    /// A function applied to this jet.
    #[inline(always)]
    pub(crate) fn call(self, function: Function) -> Self {
        let u = self.value;
        match function {
            Function::Sin => {
                let (s, c) = u.sin_cos();
                self.chain(s, c, -s)
            }
            Function::Cos => {
                let (s, c) = u.sin_cos();
                self.chain(c, -s, -c)
            }
            Function::Tan => {
                // tan′ = 1 + tan², tan″ = 2·tan·(1 + tan²).
                let w = u.tan();
                let slope = 1.0 + w * w;
                self.chain(w, slope, 2.0 * w * slope)
            }
            Function::Asin | Function::Acos => {
                // asin′ = (1 − u²)^(−1/2), asin″ = u·(1 − u²)^(−3/2); acos = π/2 − asin.
                let inverse_root = 1.0 / (1.0 - u * u).sqrt();
                let slope = inverse_root;
                let curvature = u * inverse_root * inverse_root * inverse_root;
                if function == Function::Asin {
                    self.chain(u.asin(), slope, curvature)
                } else {
                    self.chain(u.acos(), -slope, -curvature)
                }
            }
            Function::Atan => {
                // atan′ = 1/(1 + u²), atan″ = −2u/(1 + u²)².
                let slope = 1.0 / (1.0 + u * u);
                self.chain(u.atan(), slope, -2.0 * u * slope * slope)
            }
            Function::Sinh => self.chain(u.sinh(), u.cosh(), u.sinh()),
            Function::Cosh => self.chain(u.cosh(), u.sinh(), u.cosh()),
            Function::Tanh => {
                // tanh′ = 1 − tanh², tanh″ = −2·tanh·(1 − tanh²).
                let w = u.tanh();
                let slope = 1.0 - w * w;
                self.chain(w, slope, -2.0 * w * slope)
            }
            Function::Asinh => {
                // asinh′ = (u² + 1)^(−1/2), asinh″ = −u·(u² + 1)^(−3/2).
                let slope = 1.0 / (u * u + 1.0).sqrt();
                self.chain(u.asinh(), slope, -u * slope * slope * slope)
            }
            Function::Acosh => {
                // acosh′ = (u² − 1)^(−1/2), acosh″ = −u·(u² − 1)^(−3/2).
                let slope = 1.0 / (u * u - 1.0).sqrt();
                self.chain(u.acosh(), slope, -u * slope * slope * slope)
            }
            Function::Atanh => {
                // atanh′ = 1/(1 − u²), atanh″ = 2u/(1 − u²)².
                let slope = 1.0 / (1.0 - u * u);
                self.chain(u.atanh(), slope, 2.0 * u * slope * slope)
            }
            Function::Exp => {
                let w = u.exp();
                self.chain(w, w, w)
            }
            Function::Ln | Function::Log => self.logarithm(u.ln(), 1.0),
            Function::Log2 => self.logarithm(u.log2(), std::f64::consts::LN_2),
            Function::Log10 => self.logarithm(u.log10(), std::f64::consts::LN_10),
            Function::Sqrt => {
                // sqrt′ = 1/(2√u), sqrt″ = −1/(4·u^(3/2)) = −sqrt′/(2u).
                let w = u.sqrt();
                let slope = 0.5 / w;
                self.chain(w, slope, -0.5 * slope / u)
            }
        }
    }

    /// `log_b(u)` with `ln b = ln_base`: slope `1/(u·ln b)`, curvature `−1/(u²·ln b)`.
    #[inline(always)]
    fn logarithm(self, value: f64, ln_base: f64) -> Self {
        let u = self.value;
        let slope = 1.0 / (u * ln_base);
        self.chain(value, slope, -slope / u)
    }

    /// A binary operation on two jets.
    #[inline(always)]
    pub(crate) fn binary(op: BinaryOp, a: Self, b: Self) -> Self {
        match op {
            BinaryOp::Add => Self {
                value: a.value + b.value,
                first: a.first + b.first,
                second: a.second + b.second,
            },
            BinaryOp::Subtract => Self {
                value: a.value - b.value,
                first: a.first - b.first,
                second: a.second - b.second,
            },
            BinaryOp::Multiply => a.multiply(b),
            BinaryOp::Divide => a.divide(b),
            BinaryOp::Power => a.power(b),
        }
    }

    /// `a op c` for a constant `c`: [`Jet::binary`] with `Jet::constant(c)` as the right operand,
    /// where the products with the constant's zero derivatives are left out (the same numbers, but
    /// for the sign of a zero derivative of a product).
    #[inline(always)]
    pub(crate) fn with_right_constant(self, op: BinaryOp, c: f64) -> Self {
        match op {
            BinaryOp::Add => Self {
                value: self.value + c,
                first: self.first + 0.0,
                second: self.second + 0.0,
            },
            BinaryOp::Subtract => Self {
                value: self.value - c,
                first: self.first - 0.0,
                second: self.second - 0.0,
            },
            BinaryOp::Multiply => Self {
                value: self.value * c,
                first: self.first * c,
                second: self.second * c,
            },
            BinaryOp::Divide => Self {
                value: self.value / c,
                first: self.first / c,
                second: self.second / c,
            },
            BinaryOp::Power => self.power(Self::constant(c)),
        }
    }

    /// `c op a` for a constant `c`: [`Jet::binary`] with `Jet::constant(c)` as the left operand, the
    /// products with the constant's zero derivatives left out as in [`Jet::with_right_constant`].
    #[inline(always)]
    pub(crate) fn with_left_constant(self, c: f64, op: BinaryOp) -> Self {
        match op {
            BinaryOp::Add => Self {
                value: c + self.value,
                first: 0.0 + self.first,
                second: 0.0 + self.second,
            },
            BinaryOp::Subtract => Self {
                value: c - self.value,
                first: 0.0 - self.first,
                second: 0.0 - self.second,
            },
            BinaryOp::Multiply => Self {
                value: c * self.value,
                first: c * self.first,
                second: c * self.second,
            },
            BinaryOp::Divide | BinaryOp::Power => Self::binary(op, Self::constant(c), self),
        }
    }

    /// `(ab)˙ = ȧb + aḃ`, `(ab)¨ = äb + 2ȧḃ + ab̈`.
    #[inline(always)]
    fn multiply(self, b: Self) -> Self {
        let a = self;
        Self {
            value: a.value * b.value,
            first: a.first * b.value + a.value * b.first,
            second: a.second * b.value + 2.0 * a.first * b.first + a.value * b.second,
        }
    }

    /// `q = a/b` from `a = qb`: `q̇ = (ȧ − qḃ)/b`, `q̈ = (ä − 2q̇ḃ − qb̈)/b`.
    #[inline(always)]
    fn divide(self, b: Self) -> Self {
        let a = self;
        let value = a.value / b.value;
        let first = (a.first - times(value, b.first)) / b.value;
        let second = (a.second - 2.0 * times(first, b.first) - times(value, b.second)) / b.value;
        Self {
            value,
            first,
            second,
        }
    }

    /// `a^b`. With an exponent that does not move (to second order) the power rule holds for every
    /// base, negative ones included: `w = aᵇ`, `ẇ = b·aᵇ⁻¹·ȧ`, `ẅ = b(b − 1)·aᵇ⁻²·ȧ² + b·aᵇ⁻¹·ä`.
    /// Otherwise `w = exp(b·ln a)`: with `v = b·ln a`, `ẇ = w·v̇` and `ẅ = w·(v̈ + v̇²)`, where
    /// `v̇ = ḃ·ln a + b·ȧ/a` and `v̈ = b̈·ln a + 2ḃ·ȧ/a + b·(ä/a − ȧ²/a²)`.
    #[inline(always)]
    fn power(self, b: Self) -> Self {
        let a = self;
        let value = a.value.powf(b.value);
        if b.first == 0.0 && b.second == 0.0 {
            let n = b.value;
            if n == 0.0 {
                return Self::constant(value);
            }
            let slope = n * a.value.powf(n - 1.0);
            let curvature = if n == 1.0 {
                0.0
            } else {
                n * (n - 1.0) * a.value.powf(n - 2.0)
            };
            return a.chain(value, slope, curvature);
        }
        let ln_a = a.value.ln();
        let relative_rate = a.first / a.value;
        let log_first = b.first * ln_a + times(b.value, relative_rate);
        let log_second = b.second * ln_a
            + 2.0 * times(b.first, relative_rate)
            + times(b.value, a.second / a.value - relative_rate * relative_rate);
        Self {
            value,
            first: value * log_first,
            second: value * (log_second + log_first * log_first),
        }
    }
}
