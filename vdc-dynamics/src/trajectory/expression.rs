//! Trajectories given by a formula in `t`.

use std::str::FromStr;

use super::formula::{self, Program, excerpt};
use super::{DesiredState, JointTrajectory, TrajectoryError};

/// A trajectory given by a formula in `t` (seconds), with velocity and acceleration
/// from forward-mode differentiation.
///
/// The formula is parsed once, when the trajectory is built, into a flat postfix
/// program. Each evaluation runs that program on second-order jets — every
/// intermediate value carries its first and second time derivative, combined by the
/// product and chain rules — so position, velocity and acceleration come out of one
/// pass, exact to rounding, in time linear in the formula's length and without heap
/// allocation.
///
/// # Syntax
///
/// Formulas are accepted as papers print them:
///
/// - the variable `t`; numbers such as `2`, `0.3`, `.5`, `1e-3`;
/// - constants `pi`, `PI`, `π`; `e`, `E` (Euler's number); `tau`, `TAU`, `τ`;
/// - `+ - * / ^` with the usual precedence: `^` binds tightest and groups to the
///   right (`2^3^2` is 512), a leading minus binds looser than `^` (`-t^2` is
///   `-(t²)`), `*` and `/` group to the left; the typographic minus `−` and the
///   multiplication signs `×`, `·`, `⋅` are accepted too;
/// - functions, with parenthesised argument: `sin cos tan asin acos atan sinh cosh
///   tanh asinh acosh atanh exp ln log log2 log10 sqrt` (`log` is the natural
///   logarithm).
///
/// There is no implicit multiplication: write `2*t`, not `2t`. Sums and products
/// may be arbitrarily long; real nesting (parentheses, calls, signs, chains of
/// `^`) may go [`NESTING_LIMIT`](super::NESTING_LIMIT) waiting operations deep.
///
/// ```
/// use vdc_dynamics::trajectory::{ExpressionTrajectory, JointTrajectory};
///
/// let q = ExpressionTrajectory::parse("0.3*cos(2*t) + t^2")?;
/// let desired = q.evaluate(1.0);
/// assert!((desired.velocity - (-0.6 * 2.0_f64.sin() + 2.0)).abs() < 1e-12);
/// assert!((desired.acceleration - (-1.2 * 2.0_f64.cos() + 2.0)).abs() < 1e-12);
/// # Ok::<(), vdc_dynamics::trajectory::TrajectoryError>(())
/// ```
#[derive(Clone, Debug)]
pub struct ExpressionTrajectory {
    text: String,
    program: Program,
}

impl ExpressionTrajectory {
    /// Parses `text`, a formula in `t`, and compiles it.
    ///
    /// # Errors
    ///
    /// A [`TrajectoryError`] quoting the expression (at most 80 characters of it,
    /// around the fault) when the text is empty, is not well formed (naming the
    /// column), uses a variable other than `t` or an unsupported function, nests
    /// too deeply, or is not finite at `t = 0`.
    pub fn parse(text: &str) -> Result<Self, TrajectoryError> {
        if text.trim().is_empty() {
            return Err(TrajectoryError::EmptyExpression {
                expression: excerpt(text, 1),
            });
        }
        let program = formula::compile(text).map_err(|error| error.for_expression(text))?;
        let start = program.evaluate(0.0).value;
        if !start.is_finite() {
            return Err(TrajectoryError::NonFiniteAtStart {
                expression: excerpt(text, 1),
                value: start,
            });
        }
        Ok(Self {
            text: text.to_owned(),
            program,
        })
    }

    /// The formula as it was given.
    pub fn expression(&self) -> &str {
        &self.text
    }

    /// Checks that position, velocity and acceleration are all finite at `t`, e.g. at the
    /// start of a run: `sqrt(t)` is finite at 0, but its velocity is not.
    ///
    /// # Errors
    ///
    /// [`TrajectoryError::NonFiniteDerivative`] naming the first quantity that is not finite.
    pub fn check_finite_at(&self, t: f64) -> Result<(), TrajectoryError> {
        let state = self.evaluate(t);
        let quantities = [
            ("position", state.position),
            ("velocity", state.velocity),
            ("acceleration", state.acceleration),
        ];
        match quantities.into_iter().find(|(_, value)| !value.is_finite()) {
            Some((quantity, value)) => Err(TrajectoryError::NonFiniteDerivative {
                expression: excerpt(&self.text, 1),
                quantity,
                time: t,
                value,
            }),
            None => Ok(()),
        }
    }
}

impl FromStr for ExpressionTrajectory {
    type Err = TrajectoryError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        Self::parse(text)
    }
}

impl JointTrajectory for ExpressionTrajectory {
    fn evaluate(&self, t: f64) -> DesiredState {
        let jet = self.program.evaluate(t);
        DesiredState {
            position: jet.value,
            velocity: jet.first,
            acceleration: jet.second,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{NESTING_LIMIT, SUPPORTED_FUNCTIONS, SampledTrajectory};
    use super::*;
    use std::f64::consts::PI;

    const TIMES: [f64; 7] = [0.0, 0.3, 0.7, 1.3, 2.5, 5.0, 9.9];

    fn assert_close(actual: f64, expected: f64, tolerance: f64, what: &str) {
        assert!(
            (actual - expected).abs() <= tolerance,
            "{what}: got {actual}, expected {expected} (difference {})",
            (actual - expected).abs()
        );
    }

    /// Checks `text` against hand-derived position, velocity and acceleration.
    fn assert_matches(text: &str, exact: impl Fn(f64) -> DesiredState, times: &[f64]) {
        let trajectory = ExpressionTrajectory::parse(text).unwrap();
        for &t in times {
            let got = trajectory.evaluate(t);
            let want = exact(t);
            assert_close(
                got.position,
                want.position,
                1e-12,
                &format!("{text} position at {t}"),
            );
            assert_close(
                got.velocity,
                want.velocity,
                1e-12,
                &format!("{text} velocity at {t}"),
            );
            assert_close(
                got.acceleration,
                want.acceleration,
                1e-12,
                &format!("{text} acceleration at {t}"),
            );
        }
    }

    fn parse_error(text: &str) -> TrajectoryError {
        ExpressionTrajectory::parse(text).unwrap_err()
    }

    #[test]
    fn paper_expression_with_three_eighths_offset() {
        // q = 3π/8 − π/8·sin(ωt − π/2) with ω = π/5.
        let omega = PI / 5.0;
        assert_matches(
            "3*pi/8 - pi/8*sin(pi*t/5 - pi/2)",
            |t| {
                let phase = omega * t - PI / 2.0;
                DesiredState {
                    position: 3.0 * PI / 8.0 - PI / 8.0 * phase.sin(),
                    velocity: -PI / 8.0 * omega * phase.cos(),
                    acceleration: PI / 8.0 * omega * omega * phase.sin(),
                }
            },
            &TIMES,
        );
    }

    #[test]
    fn paper_expression_with_spaces() {
        let omega = PI / 5.0;
        assert_matches(
            "pi / 4 - pi / 4 * sin(pi * t / 5 - pi / 2)",
            |t| {
                let phase = omega * t - PI / 2.0;
                DesiredState {
                    position: PI / 4.0 - PI / 4.0 * phase.sin(),
                    velocity: -PI / 4.0 * omega * phase.cos(),
                    acceleration: PI / 4.0 * omega * omega * phase.sin(),
                }
            },
            &TIMES,
        );
    }

    #[test]
    fn zero_expression_is_at_rest() {
        assert_matches("0", |_| DesiredState::default(), &TIMES);
    }

    #[test]
    fn constant_formula_has_no_motion() {
        assert_matches(
            "pi/3",
            |_| DesiredState {
                position: PI / 3.0,
                ..DesiredState::default()
            },
            &TIMES,
        );
    }

    #[test]
    fn cosine_plus_square() {
        assert_matches(
            "0.3*cos(2*t)+t^2",
            |t| DesiredState {
                position: 0.3 * (2.0 * t).cos() + t * t,
                velocity: -0.6 * (2.0 * t).sin() + 2.0 * t,
                acceleration: -1.2 * (2.0 * t).cos() + 2.0,
            },
            &TIMES,
        );
    }

    #[test]
    fn leading_minus_binds_looser_than_power() {
        assert_matches(
            "-t^2",
            |t| DesiredState {
                position: -t * t,
                velocity: -2.0 * t,
                acceleration: -2.0,
            },
            &TIMES,
        );
        assert_matches(
            "exp(-t^2)",
            |t| {
                let g = (-t * t).exp();
                DesiredState {
                    position: g,
                    velocity: -2.0 * t * g,
                    acceleration: (4.0 * t * t - 2.0) * g,
                }
            },
            &TIMES,
        );
    }

    #[test]
    fn power_groups_to_the_right() {
        let q = ExpressionTrajectory::parse("2^3^2").unwrap();
        assert_eq!(q.evaluate(0.0).position, 512.0);
        assert_matches(
            "2^-t^2",
            |t| {
                let g = 2f64.powf(-t * t);
                let ln2 = 2f64.ln();
                DesiredState {
                    position: g,
                    velocity: -2.0 * ln2 * t * g,
                    acceleration: (4.0 * ln2 * ln2 * t * t - 2.0 * ln2) * g,
                }
            },
            &[0.0, 0.3, 0.7, 1.3, 2.5],
        );
    }

    #[test]
    fn division_and_multiplication_group_to_the_left() {
        assert_matches(
            "t/2*3 - 8/4/2*t",
            |t| DesiredState {
                position: t / 2.0 * 3.0 - t,
                velocity: 0.5,
                acceleration: 0.0,
            },
            &TIMES,
        );
    }

    #[test]
    fn quotients_products_and_functions_of_functions() {
        assert_matches(
            "sin(t)*exp(-t)/(1+t^2)",
            |t| {
                let (s, c, e, d) = (t.sin(), t.cos(), (-t).exp(), 1.0 + t * t);
                // q = u / d with u = s·e, u' = (c − s)e, u'' = −2c·e.
                let u = s * e;
                let du = (c - s) * e;
                let ddu = -2.0 * c * e;
                let dd = 2.0 * t;
                DesiredState {
                    position: u / d,
                    velocity: (du * d - u * dd) / (d * d),
                    acceleration: ddu / d - 2.0 * du * dd / (d * d) - u * 2.0 / (d * d)
                        + 2.0 * u * dd * dd / (d * d * d),
                }
            },
            &TIMES,
        );
        assert_matches(
            "tan(t/4) + atan(t) + sqrt(1 + t^2)",
            |t| {
                let sec2 = 1.0 / (t / 4.0).cos().powi(2);
                let r = (1.0 + t * t).sqrt();
                DesiredState {
                    position: (t / 4.0).tan() + t.atan() + r,
                    velocity: sec2 / 4.0 + 1.0 / (1.0 + t * t) + t / r,
                    acceleration: sec2 * (t / 4.0).tan() / 8.0 - 2.0 * t / (1.0 + t * t).powi(2)
                        + 1.0 / (r * r * r),
                }
            },
            &TIMES,
        );
        assert_matches(
            "ln(1 + t) + cosh(t/3) + 1e-3*t^3",
            |t| DesiredState {
                position: (1.0 + t).ln() + (t / 3.0).cosh() + 1e-3 * t.powi(3),
                velocity: 1.0 / (1.0 + t) + (t / 3.0).sinh() / 3.0 + 3e-3 * t * t,
                acceleration: -1.0 / (1.0 + t).powi(2) + (t / 3.0).cosh() / 9.0 + 6e-3 * t,
            },
            &TIMES,
        );
    }

    #[test]
    fn long_polynomial() {
        let text = (0..=16)
            .map(|k| format!("{}*t^{k}", k + 1))
            .collect::<Vec<_>>()
            .join(" + ");
        let exact = |t: f64| {
            let mut state = DesiredState::default();
            for k in 0..=16 {
                let (c, k) = (f64::from(k + 1), k);
                state.position += c * t.powi(k);
                if k >= 1 {
                    state.velocity += c * f64::from(k) * t.powi(k - 1);
                }
                if k >= 2 {
                    state.acceleration += c * f64::from(k * (k - 1)) * t.powi(k - 2);
                }
            }
            state
        };
        let trajectory = ExpressionTrajectory::parse(&text).unwrap();
        for t in [0.0, 0.3, 0.7, 1.1] {
            let (got, want) = (trajectory.evaluate(t), exact(t));
            assert_close(
                got.position,
                want.position,
                1e-9 * want.position.abs(),
                "position",
            );
            assert_close(
                got.velocity,
                want.velocity,
                1e-9 * want.velocity.abs(),
                "velocity",
            );
            assert_close(
                got.acceleration,
                want.acceleration,
                1e-9 * want.acceleration.abs().max(1.0),
                "acceleration",
            );
        }
    }

    #[test]
    fn pi_spellings_are_equivalent() {
        let spellings = [
            "3*pi/8 - pi/8*sin(pi*t/5 - pi/2)",
            "3*PI/8 - PI/8*sin(PI*t/5 - PI/2)",
            "3*π/8 - π/8*sin(π*t/5 - π/2)",
            "3*π/8 - pi/8*sin(PI*t/5 - π/2)",
        ];
        let reference = ExpressionTrajectory::parse(spellings[0]).unwrap();
        for spelling in &spellings[1..] {
            let other = ExpressionTrajectory::parse(spelling).unwrap();
            for t in TIMES {
                assert_eq!(
                    other.evaluate(t),
                    reference.evaluate(t),
                    "{spelling} at {t}"
                );
            }
        }
    }

    #[test]
    fn typographic_operators_are_accepted() {
        let plain = ExpressionTrajectory::parse("2*t - 1").unwrap();
        for typeset in ["2×t − 1", "2·t − 1", "2⋅t – 1"] {
            let other = ExpressionTrajectory::parse(typeset).unwrap();
            assert_eq!(other.evaluate(1.5), plain.evaluate(1.5), "{typeset}");
        }
    }

    #[test]
    fn identifiers_containing_pi_are_not_mangled() {
        for (text, name) in [
            ("pitch", "pitch"),
            ("pi*pitch + t", "pitch"),
            ("spin*t", "spin"),
        ] {
            match parse_error(text) {
                TrajectoryError::UnknownVariable {
                    expression,
                    name: found,
                    ..
                } => {
                    assert_eq!(expression, text);
                    assert_eq!(found, name);
                }
                other => panic!("{text}: unexpected error {other:?}"),
            }
        }
    }

    #[test]
    fn unknown_variable_message_names_it() {
        assert_eq!(
            parse_error("x+1").to_string(),
            r#"unknown variable 'x' at column 1 in expression "x+1" (only t is allowed)"#
        );
        assert!(matches!(
            parse_error("T + 1"),
            TrajectoryError::UnknownVariable { name, .. } if name == "T"
        ));
    }

    #[test]
    fn empty_expression_is_rejected() {
        for text in ["", "   ", "\t\n"] {
            assert!(
                matches!(parse_error(text), TrajectoryError::EmptyExpression { .. }),
                "{text:?}"
            );
        }
    }

    #[test]
    fn bad_syntax_is_rejected_with_a_position() {
        for (text, fragment) in [
            ("t+", "ends where a value is expected"),
            ("2t", "missing operator before 't' at column 2"),
            ("2 pi", "missing operator before 'pi' at column 3"),
            ("(t", "missing ')' for '(' at column 1"),
            ("t)", "unmatched ')' at column 2"),
            ("t*/2", "expected a value before '/' at column 3"),
            (
                "sin t",
                "function 'sin' at column 1 must be followed by '('",
            ),
            ("t % 2", "unexpected character '%' at column 3"),
            ("1.5.3", "missing operator before '.3' at column 4"),
            ("{t}", "unexpected character '{' at column 1"),
            ("1e999*t", "number '1e999' at column 1 is out of range"),
        ] {
            match parse_error(text) {
                TrajectoryError::Syntax {
                    expression,
                    message,
                } => {
                    assert_eq!(expression, text);
                    assert!(message.contains(fragment), "{text}: {message}");
                }
                other => panic!("{text}: unexpected error {other:?}"),
            }
        }
    }

    #[test]
    fn unsupported_functions_are_named() {
        for (text, name) in [("abs(t)", "abs"), ("foo(t) + 1", "foo")] {
            let error = parse_error(text);
            assert!(
                matches!(&error, TrajectoryError::UnsupportedFunction { name: found, .. } if found == name),
                "{text}: {error:?}"
            );
            assert!(error.to_string().contains("supported: sin, cos"));
        }
    }

    #[test]
    fn supported_function_list_is_complete() {
        let names: Vec<&str> = formula::Function::ALL.iter().map(|f| f.name()).collect();
        assert_eq!(SUPPORTED_FUNCTIONS, names.join(", "));
    }

    #[test]
    fn real_nesting_is_limited_with_the_column_where_the_limit_is_passed() {
        let nested = |levels: usize| format!("{}t{}", "(".repeat(levels), ")".repeat(levels));
        assert!(ExpressionTrajectory::parse(&nested(NESTING_LIMIT)).is_ok());
        assert_eq!(
            parse_error(&nested(NESTING_LIMIT + 1)),
            TrajectoryError::TooDeeplyNested {
                expression: excerpt(&nested(NESTING_LIMIT + 1), NESTING_LIMIT + 1),
                limit: NESTING_LIMIT,
                column: NESTING_LIMIT + 1,
            }
        );
        // Endless opening parentheses stop at the limit, without exhausting any stack.
        let text = format!("{}t", "(".repeat(1_000_000));
        assert!(matches!(
            parse_error(&text),
            TrajectoryError::TooDeeplyNested { limit: NESTING_LIMIT, column, .. }
                if column == NESTING_LIMIT + 1
        ));
        // A chain of powers groups to the right, so each `^` waits for its right-hand side.
        let text = vec!["t"; NESTING_LIMIT + 2].join("^");
        assert!(matches!(
            parse_error(&text),
            TrajectoryError::TooDeeplyNested {
                limit: NESTING_LIMIT,
                ..
            }
        ));
        let message = parse_error(&format!("{}t", "sin(".repeat(300))).to_string();
        assert!(
            message.contains("is nested too deeply at column 1025 (more than 256 levels"),
            "{message}"
        );
    }

    #[test]
    fn long_sums_are_regrouped_to_stay_shallow() {
        // 1 + 2t − 3t² + 4t³ − … with 100 terms, far deeper than 32 levels if
        // differentiated as written.
        let text = (0..100)
            .map(|k| format!("{}*t^{k}", k + 1))
            .enumerate()
            .fold(String::new(), |text, (k, term)| match k {
                0 => term,
                _ if k % 2 == 0 => text + " - " + &term,
                _ => text + " + " + &term,
            });
        let sign = |k: i32| if k > 0 && k % 2 == 0 { -1.0 } else { 1.0 };
        let exact = |t: f64| {
            let mut state = DesiredState::default();
            for k in 0..100 {
                let c = sign(k) * f64::from(k + 1);
                state.position += c * t.powi(k);
                if k >= 1 {
                    state.velocity += c * f64::from(k) * t.powi(k - 1);
                }
                if k >= 2 {
                    state.acceleration += c * f64::from(k * (k - 1)) * t.powi(k - 2);
                }
            }
            state
        };
        let trajectory = ExpressionTrajectory::parse(&text).unwrap();
        for t in [0.0, 0.3, 0.5] {
            let (got, want) = (trajectory.evaluate(t), exact(t));
            assert_close(got.position, want.position, 1e-12, "position");
            assert_close(got.velocity, want.velocity, 1e-12, "velocity");
            assert_close(got.acceleration, want.acceleration, 1e-11, "acceleration");
        }
    }

    #[test]
    fn nested_functions_within_the_limit_differentiate() {
        let depth = 200;
        let text = format!("{}t{}", "sin(".repeat(depth), ")".repeat(depth));
        let trajectory = ExpressionTrajectory::parse(&text).unwrap();
        let t = 0.4;
        // Chain rule, iterated: value and first two derivatives of sin∘…∘sin.
        let (mut value, mut first, mut second) = (t, 1.0, 0.0);
        for _ in 0..depth {
            let (s, c) = (f64::sin(value), f64::cos(value));
            second = c * second - s * first * first;
            first *= c;
            value = s;
        }
        let got = trajectory.evaluate(t);
        assert_close(got.position, value, 1e-12, "position");
        assert_close(got.velocity, first, 1e-12, "velocity");
        assert_close(got.acceleration, second, 1e-12, "acceleration");
    }

    #[test]
    fn non_finite_at_start_is_rejected() {
        for text in ["1/t", "ln(t)", "sqrt(t - 1)"] {
            assert!(
                matches!(parse_error(text), TrajectoryError::NonFiniteAtStart { .. }),
                "{text}"
            );
        }
    }

    #[test]
    fn non_finite_values_later_are_returned_as_is() {
        let q = ExpressionTrajectory::parse("1/(t - 1)").unwrap();
        assert!(q.evaluate(1.0).position.is_infinite());
        let q = ExpressionTrajectory::parse("sqrt(t)").unwrap();
        let start = q.evaluate(0.0);
        assert_eq!(start.position, 0.0);
        assert!(start.velocity.is_infinite());
        assert!(q.evaluate(-1.0).position.is_nan());
    }

    #[test]
    fn error_messages_are_single_lines() {
        let errors = [
            parse_error(""),
            parse_error("t +\n"),
            parse_error("x\n+1"),
            parse_error("abs(t)"),
            parse_error("1/t"),
            SampledTrajectory::new(&[0.0], &[0.0]).unwrap_err(),
        ];
        for error in errors {
            let message = error.to_string();
            assert!(!message.contains('\n'), "{message}");
        }
    }

    #[test]
    fn expression_text_and_from_str() {
        let q: ExpressionTrajectory = "t^2".parse().unwrap();
        assert_eq!(q.expression(), "t^2");
        assert_eq!(q.evaluate(3.0).position, 9.0);
    }
}
