//! Desired joint trajectories: where each joint should be at time `t`, and how fast
//! it should be moving and accelerating there.
//!
//! A VDC controller needs, for every actuated joint and at every control step, the
//! desired position `q_d(t)` together with its first and second time derivatives:
//! the required velocity `q̇_r = q̇_d + λ(q_d − q)` and its time derivative are built
//! from them. This module provides them behind one trait, [`JointTrajectory`], with
//! four sources:
//!
//! - [`ExpressionTrajectory`]: a formula in `t`, written the way papers print their
//!   test trajectories, e.g. `3*pi/8 - pi/8*sin(pi*t/5 - pi/2)`. Velocity and
//!   acceleration are derived symbolically once, when the formula is parsed.
//! - [`ConstantTrajectory`]: hold one position.
//! - [`SampledTrajectory`]: a natural cubic spline through `(time, position)`
//!   samples, e.g. a recorded or planned path.
//! - [`ClosureTrajectory`]: any Rust function of `t`.
//!
//! [`JointTrajectory::evaluate`] never allocates, so trajectories can be evaluated
//! inside an allocation-free control loop.
//!
//! ```
//! use vdc_dynamics::trajectory::{ExpressionTrajectory, JointTrajectory};
//!
//! let shoulder = ExpressionTrajectory::parse("pi/4 - pi/4*sin(pi*t/5 - pi/2)")?;
//! let desired = shoulder.evaluate(0.0);
//! assert!((desired.position - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
//! assert!(desired.velocity.abs() < 1e-12);
//! # Ok::<(), vdc_dynamics::trajectory::TrajectoryError>(())
//! ```

use std::fmt;
use std::str::FromStr;

use exmex::prelude::*;

/// Desired position of one joint at one instant, with its first two time derivatives.
///
/// Units follow the joint: radians for revolute joints, metres for prismatic ones,
/// per second and per second squared for the derivatives.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DesiredState {
    /// Desired joint position `q_d(t)`.
    pub position: f64,
    /// Desired joint velocity `dq_d/dt`.
    pub velocity: f64,
    /// Desired joint acceleration `d²q_d/dt²`.
    pub acceleration: f64,
}

/// A desired trajectory for one joint.
///
/// Implementations must not allocate in [`evaluate`](JointTrajectory::evaluate):
/// it is called from the control loop at every step.
pub trait JointTrajectory: Send + Sync + fmt::Debug {
    /// Desired position, velocity and acceleration at time `t` (seconds).
    ///
    /// Non-finite results (e.g. a formula dividing by zero at this `t`) are returned
    /// as they are; checking them is up to the caller.
    fn evaluate(&self, t: f64) -> DesiredState;
}

/// Why a trajectory could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// The expression text is empty or only whitespace.
    #[error("empty expression {expression:?} (expected a formula in t)")]
    EmptyExpression {
        /// The expression as given.
        expression: String,
    },
    /// The expression is not well formed.
    #[error("syntax error in expression {expression:?}: {message}")]
    Syntax {
        /// The expression as given.
        expression: String,
        /// What is wrong and where (1-based character column).
        message: String,
    },
    /// The expression names a variable other than `t`.
    #[error("unknown variable '{name}' in expression {expression:?} (only t is allowed)")]
    UnknownVariable {
        /// The expression as given.
        expression: String,
        /// The offending name.
        name: String,
    },
    /// The expression calls a function that is not supported.
    #[error(
        "unsupported function '{name}' in expression {expression:?} (supported: {supported})",
        supported = SUPPORTED_FUNCTIONS
    )]
    UnsupportedFunction {
        /// The expression as given.
        expression: String,
        /// The offending function name.
        name: String,
    },
    /// The expression nests operations more deeply than this module evaluates.
    #[error("expression {expression:?} is nested too deeply (more than {limit} levels)")]
    TooDeeplyNested {
        /// The expression as given.
        expression: String,
        /// The deepest nesting accepted.
        limit: usize,
    },
    /// The symbolic differentiation of the expression failed.
    #[error("cannot differentiate expression {expression:?}: {message}")]
    Differentiation {
        /// The expression as given.
        expression: String,
        /// What went wrong, on one line.
        message: String,
    },
    /// The position given by the expression at `t = 0` is infinite or NaN.
    #[error("expression {expression:?} is not finite at t = 0 (it gives {value})")]
    NonFiniteAtStart {
        /// The expression as given.
        expression: String,
        /// The value at `t = 0`.
        value: f64,
    },
    /// The times and positions given for a sampled trajectory differ in number.
    #[error("sample count mismatch: {times} times but {positions} positions")]
    SampleCountMismatch {
        /// Number of times given.
        times: usize,
        /// Number of positions given.
        positions: usize,
    },
    /// A sampled trajectory needs at least two samples.
    #[error("too few samples: {count} given, at least 2 needed")]
    TooFewSamples {
        /// Number of samples given.
        count: usize,
    },
    /// A sample time or position is infinite or NaN.
    #[error("sample {index} is not finite (time {time}, position {position})")]
    NonFiniteSample {
        /// Index of the sample.
        index: usize,
        /// Its time.
        time: f64,
        /// Its position.
        position: f64,
    },
    /// Sample times do not strictly increase.
    #[error(
        "sample times must strictly increase, but sample {index} at time {time} follows time {previous}"
    )]
    NonIncreasingTimes {
        /// Index of the first sample whose time is not after its predecessor's.
        index: usize,
        /// Its time.
        time: f64,
        /// The predecessor's time.
        previous: f64,
    },
    /// The spline through the samples overflows (times extremely close together or
    /// positions extremely large).
    #[error(
        "the spline through the samples is not finite (samples too close together or too large)"
    )]
    NonFiniteSpline,
}

/// Holds one position: zero velocity and acceleration at all times.
///
/// ```
/// use vdc_dynamics::trajectory::{ConstantTrajectory, JointTrajectory};
///
/// let elbow = ConstantTrajectory(0.5);
/// assert_eq!(elbow.evaluate(3.0).position, 0.5);
/// assert_eq!(elbow.evaluate(3.0).velocity, 0.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ConstantTrajectory(pub f64);

impl JointTrajectory for ConstantTrajectory {
    fn evaluate(&self, _t: f64) -> DesiredState {
        DesiredState {
            position: self.0,
            velocity: 0.0,
            acceleration: 0.0,
        }
    }
}

/// A trajectory given by a Rust function of time.
///
/// The function supplies position, velocity and acceleration itself; it must not
/// allocate if the trajectory is used in an allocation-free control loop.
///
/// ```
/// use vdc_dynamics::trajectory::{ClosureTrajectory, DesiredState, JointTrajectory};
///
/// let ramp = ClosureTrajectory::new(|t: f64| DesiredState {
///     position: 0.1 * t,
///     velocity: 0.1,
///     acceleration: 0.0,
/// });
/// assert_eq!(ramp.evaluate(2.0).position, 0.2);
/// ```
#[derive(Clone, Copy)]
pub struct ClosureTrajectory<F> {
    function: F,
}

impl<F> ClosureTrajectory<F>
where
    F: Fn(f64) -> DesiredState + Send + Sync,
{
    /// Wraps `function`, which maps a time in seconds to the desired state.
    pub fn new(function: F) -> Self {
        Self { function }
    }
}

impl<F> fmt::Debug for ClosureTrajectory<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ClosureTrajectory").finish_non_exhaustive()
    }
}

impl<F> JointTrajectory for ClosureTrajectory<F>
where
    F: Fn(f64) -> DesiredState + Send + Sync,
{
    fn evaluate(&self, t: f64) -> DesiredState {
        (self.function)(t)
    }
}

/// A trajectory given by a formula in `t` (seconds), with velocity and acceleration
/// from symbolic differentiation.
///
/// The formula is parsed and differentiated twice when the trajectory is built;
/// each of the three is then compiled to a small stack program, so evaluation is
/// fast and allocation-free.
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
/// There is no implicit multiplication: write `2*t`, not `2t`.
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
    position: formula::Program,
    velocity: formula::Program,
    acceleration: formula::Program,
}

impl ExpressionTrajectory {
    /// Parses `text`, a formula in `t`, and derives its velocity and acceleration.
    ///
    /// Symbolic differentiation recurses deeply, so this runs on a short-lived helper
    /// thread with a large stack: build trajectories at setup, not in the control
    /// loop. Long sums and products are regrouped into balanced trees first; what
    /// remains may nest at most 32 levels deep.
    ///
    /// # Errors
    ///
    /// A [`TrajectoryError`] naming the expression when the text is empty, is not
    /// well formed, uses a variable other than `t` or an unsupported function, nests
    /// too deeply, cannot be differentiated, or is not finite at `t = 0`.
    pub fn parse(text: &str) -> Result<Self, TrajectoryError> {
        if text.trim().is_empty() {
            return Err(TrajectoryError::EmptyExpression {
                expression: text.to_owned(),
            });
        }
        let [position, velocity, acceleration] = formula::on_large_stack(|| formula::compile(text))
            .map_err(|error| error.for_expression(text))?;
        let start = position.evaluate(0.0);
        if !start.is_finite() {
            return Err(TrajectoryError::NonFiniteAtStart {
                expression: text.to_owned(),
                value: start,
            });
        }
        Ok(Self {
            text: text.to_owned(),
            position,
            velocity,
            acceleration,
        })
    }

    /// The formula as it was given.
    pub fn expression(&self) -> &str {
        &self.text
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
        DesiredState {
            position: self.position.evaluate(t),
            velocity: self.velocity.evaluate(t),
            acceleration: self.acceleration.evaluate(t),
        }
    }
}

/// A natural cubic spline through `(time, position)` samples.
///
/// Position, velocity and acceleration are continuous; the acceleration is zero at
/// the first and last sample (the "natural" end condition). Before the first sample
/// the trajectory holds the first position, after the last it holds the last one,
/// with zero velocity and acceleration.
///
/// ```
/// use vdc_dynamics::trajectory::{JointTrajectory, SampledTrajectory};
///
/// let wrist = SampledTrajectory::new(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0])?;
/// assert!((wrist.evaluate(1.0).position - 1.0).abs() < 1e-12);
/// assert_eq!(wrist.evaluate(5.0).position, 0.0);
/// # Ok::<(), vdc_dynamics::trajectory::TrajectoryError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct SampledTrajectory {
    times: Vec<f64>,
    positions: Vec<f64>,
    /// Second derivative of the spline at each sample.
    curvatures: Vec<f64>,
}

impl SampledTrajectory {
    /// Builds the spline through the samples `(times[i], positions[i])`.
    ///
    /// # Errors
    ///
    /// A [`TrajectoryError`] when the slices differ in length, hold fewer than two
    /// samples, contain a non-finite value or times that do not strictly increase.
    pub fn new(times: &[f64], positions: &[f64]) -> Result<Self, TrajectoryError> {
        if times.len() != positions.len() {
            return Err(TrajectoryError::SampleCountMismatch {
                times: times.len(),
                positions: positions.len(),
            });
        }
        if times.len() < 2 {
            return Err(TrajectoryError::TooFewSamples { count: times.len() });
        }
        for (index, (&time, &position)) in times.iter().zip(positions).enumerate() {
            if !time.is_finite() || !position.is_finite() {
                return Err(TrajectoryError::NonFiniteSample {
                    index,
                    time,
                    position,
                });
            }
        }
        for (index, pair) in times.windows(2).enumerate() {
            if pair[1] <= pair[0] {
                return Err(TrajectoryError::NonIncreasingTimes {
                    index: index + 1,
                    time: pair[1],
                    previous: pair[0],
                });
            }
        }
        let curvatures = natural_spline_curvatures(times, positions);
        if curvatures.iter().any(|c| !c.is_finite()) {
            return Err(TrajectoryError::NonFiniteSpline);
        }
        Ok(Self {
            times: times.to_vec(),
            positions: positions.to_vec(),
            curvatures,
        })
    }

    /// Time of the first sample.
    pub fn start_time(&self) -> f64 {
        self.times[0]
    }

    /// Time of the last sample.
    pub fn end_time(&self) -> f64 {
        self.times[self.times.len() - 1]
    }
}

impl JointTrajectory for SampledTrajectory {
    fn evaluate(&self, t: f64) -> DesiredState {
        let last = self.times.len() - 1;
        let hold = |position| DesiredState {
            position,
            velocity: 0.0,
            acceleration: 0.0,
        };
        if t < self.times[0] {
            return hold(self.positions[0]);
        }
        if t > self.times[last] {
            return hold(self.positions[last]);
        }
        // Index of the interval [times[i], times[i + 1]] holding t; the last sample
        // itself belongs to the last interval.
        let i = self
            .times
            .partition_point(|&time| time <= t)
            .saturating_sub(1)
            .min(last - 1);
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        let (q0, q1) = (self.positions[i], self.positions[i + 1]);
        let (c0, c1) = (self.curvatures[i], self.curvatures[i + 1]);
        let h = t1 - t0;
        let a = (t1 - t) / h;
        let b = (t - t0) / h;
        DesiredState {
            position: a * q0 + b * q1 + ((a * a * a - a) * c0 + (b * b * b - b) * c1) * h * h / 6.0,
            velocity: (q1 - q0) / h
                + ((3.0 * b * b - 1.0) * c1 - (3.0 * a * a - 1.0) * c0) * h / 6.0,
            acceleration: a * c0 + b * c1,
        }
    }
}

/// Second derivatives at the samples of the natural cubic spline through them.
///
/// Continuity of the first derivative at each interior sample gives a tridiagonal,
/// diagonally dominant system, solved by forward elimination and back substitution.
fn natural_spline_curvatures(times: &[f64], positions: &[f64]) -> Vec<f64> {
    let n = times.len();
    let mut curvatures = vec![0.0; n];
    if n < 3 {
        return curvatures;
    }
    let width = |i: usize| times[i + 1] - times[i];
    let slope = |i: usize| (positions[i + 1] - positions[i]) / width(i);
    // After elimination, row i reads: curvature[i] + upper[i] * curvature[i + 1] = rhs[i].
    let mut upper = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    for i in 1..n - 1 {
        let below = width(i - 1);
        let above = width(i);
        let diagonal = 2.0 * (below + above) - below * upper[i - 1];
        upper[i] = above / diagonal;
        rhs[i] = (6.0 * (slope(i) - slope(i - 1)) - below * rhs[i - 1]) / diagonal;
    }
    for i in (1..n - 1).rev() {
        curvatures[i] = rhs[i] - upper[i] * curvatures[i + 1];
    }
    curvatures
}

/// Function names accepted in expressions, for error messages.
const SUPPORTED_FUNCTIONS: &str = "sin, cos, tan, asin, acos, atan, sinh, cosh, tanh, asinh, acosh, atanh, exp, ln, log, log2, log10, sqrt";

/// Formula parsing, symbolic differentiation through exmex, and compilation to
/// allocation-free stack programs.
///
/// Exmex differentiates symbolically, but its own evaluation spills to the heap for
/// larger expressions, and its parser reads `-t^2` as `(-t)^2` and `2^3^2` as
/// `(2^3)^2`. So the paper's text is parsed here with the usual conventions and
/// handed to exmex with every binary operation parenthesised (leaving no precedence
/// to interpret); exmex's derivatives are read back from its printed form under
/// exmex's own conventions. All three are compiled to `Program`s and checked
/// against exmex's evaluation.
///
/// Exmex recurses with large stack frames, up to a megabyte per nesting level in
/// unoptimised builds, so the work runs on a helper thread with a large stack, and
/// long sums and products are regrouped into balanced trees to keep them shallow.
mod formula {
    use super::*;

    /// Deepest nesting the parser accepts; bounds the recursion of the passes here.
    const PAPER_DEPTH_LIMIT: usize = 256;
    /// Deepest (balanced) formula handed to exmex; its time and memory grow steeply
    /// with depth, and 32 levels stay well within a second.
    const DIFFERENTIATION_DEPTH_LIMIT: usize = 32;
    /// Derivatives nest deeper than the formula they come from.
    const DERIVATIVE_DEPTH_LIMIT: usize = 1024;
    /// Stack of the helper thread; only the part actually used is committed.
    const HELPER_STACK_BYTES: usize = 256 << 20;
    /// Evaluation stack slots; a program needing more is rejected at compile time.
    /// With operands ordered by need, a program of n operands needs at most
    /// log2(n) + 1 slots, so this is never reached in practice.
    const STACK_SLOTS: usize = 32;
    /// Times at which the compiled programs are checked against exmex.
    const CHECK_TIMES: [f64; 5] = [0.0, 0.25, 1.0, 2.5, 7.75];

    /// Runs `work` on a helper thread with a large stack.
    pub(super) fn on_large_stack<R: Send>(
        work: impl FnOnce() -> Result<R, FormulaError> + Send,
    ) -> Result<R, FormulaError> {
        std::thread::scope(|scope| {
            let worker = std::thread::Builder::new()
                .stack_size(HELPER_STACK_BYTES)
                .spawn_scoped(scope, work)
                .map_err(|error| {
                    FormulaError::Differentiation(format!("cannot start a helper thread: {error}"))
                })?;
            worker.join().unwrap_or_else(|panic| {
                let reason = panic
                    .downcast_ref::<&str>()
                    .map(|reason| (*reason).to_owned())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_default();
                Err(FormulaError::Differentiation(format!(
                    "internal error: {reason}"
                )))
            })
        })
    }

    /// Parses a paper's formula and compiles it with its first and second derivative.
    pub(super) fn compile(text: &str) -> Result<[Program; 3], FormulaError> {
        let position = balance(parse(text, Dialect::Paper)?);
        if !position.contains_time() {
            let at_rest = Program::compile(&Ast::Number(0.0))?;
            return Ok([Program::compile(&position)?, at_rest.clone(), at_rest]);
        }
        if position.depth() > DIFFERENTIATION_DEPTH_LIMIT {
            return Err(FormulaError::TooDeep(DIFFERENTIATION_DEPTH_LIMIT));
        }
        let exmex_forms = differentiate_twice(&position)?;
        let programs = [
            Program::compile(&position)?,
            Program::compile(&read_back(&exmex_forms[1])?)?,
            Program::compile(&read_back(&exmex_forms[2])?)?,
        ];
        check_against_exmex(&programs, &exmex_forms)?;
        Ok(programs)
    }

    /// What went wrong, before it is tied to the expression text.
    #[derive(Debug)]
    pub(super) enum FormulaError {
        Syntax(String),
        UnknownVariable(String),
        UnsupportedFunction(String),
        TooDeep(usize),
        Differentiation(String),
    }

    impl FormulaError {
        pub(super) fn for_expression(self, text: &str) -> TrajectoryError {
            let expression = text.to_owned();
            match self {
                Self::Syntax(message) => TrajectoryError::Syntax {
                    expression,
                    message,
                },
                Self::UnknownVariable(name) => {
                    TrajectoryError::UnknownVariable { expression, name }
                }
                Self::UnsupportedFunction(name) => {
                    TrajectoryError::UnsupportedFunction { expression, name }
                }
                Self::TooDeep(limit) => TrajectoryError::TooDeeplyNested { expression, limit },
                Self::Differentiation(message) => TrajectoryError::Differentiation {
                    expression,
                    message: one_line(&message),
                },
            }
        }
    }

    fn one_line(message: &str) -> String {
        message.split_whitespace().collect::<Vec<_>>().join(" ")
    }

    /// Which conventions a text follows.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    enum Dialect {
        /// Formulas as printed in papers: usual precedence, constants by name.
        Paper,
        /// Exmex's printed expressions: unary operators bind tightest, `/` binds
        /// tighter than `*`, everything groups to the left, variables are braced,
        /// and numbers may be `NaN` or `inf`.
        Exmex,
    }

    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub(super) enum Function {
        Sin,
        Cos,
        Tan,
        Asin,
        Acos,
        Atan,
        Sinh,
        Cosh,
        Tanh,
        Asinh,
        Acosh,
        Atanh,
        Exp,
        Ln,
        Log,
        Log2,
        Log10,
        Sqrt,
    }

    impl Function {
        pub(super) const ALL: [Function; 18] = [
            Self::Sin,
            Self::Cos,
            Self::Tan,
            Self::Asin,
            Self::Acos,
            Self::Atan,
            Self::Sinh,
            Self::Cosh,
            Self::Tanh,
            Self::Asinh,
            Self::Acosh,
            Self::Atanh,
            Self::Exp,
            Self::Ln,
            Self::Log,
            Self::Log2,
            Self::Log10,
            Self::Sqrt,
        ];

        fn from_name(name: &str) -> Option<Self> {
            Self::ALL.into_iter().find(|f| f.name() == name)
        }

        /// The name, which is also exmex's.
        pub(super) fn name(self) -> &'static str {
            match self {
                Self::Sin => "sin",
                Self::Cos => "cos",
                Self::Tan => "tan",
                Self::Asin => "asin",
                Self::Acos => "acos",
                Self::Atan => "atan",
                Self::Sinh => "sinh",
                Self::Cosh => "cosh",
                Self::Tanh => "tanh",
                Self::Asinh => "asinh",
                Self::Acosh => "acosh",
                Self::Atanh => "atanh",
                Self::Exp => "exp",
                Self::Ln => "ln",
                Self::Log => "log",
                Self::Log2 => "log2",
                Self::Log10 => "log10",
                Self::Sqrt => "sqrt",
            }
        }

        fn apply(self, x: f64) -> f64 {
            match self {
                Self::Sin => x.sin(),
                Self::Cos => x.cos(),
                Self::Tan => x.tan(),
                Self::Asin => x.asin(),
                Self::Acos => x.acos(),
                Self::Atan => x.atan(),
                Self::Sinh => x.sinh(),
                Self::Cosh => x.cosh(),
                Self::Tanh => x.tanh(),
                Self::Asinh => x.asinh(),
                Self::Acosh => x.acosh(),
                Self::Atanh => x.atanh(),
                Self::Exp => x.exp(),
                Self::Ln | Self::Log => x.ln(),
                Self::Log2 => x.log2(),
                Self::Log10 => x.log10(),
                Self::Sqrt => x.sqrt(),
            }
        }
    }

    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    enum BinaryOp {
        Add,
        Subtract,
        Multiply,
        Divide,
        Power,
    }

    impl BinaryOp {
        fn symbol(self) -> char {
            match self {
                Self::Add => '+',
                Self::Subtract => '-',
                Self::Multiply => '*',
                Self::Divide => '/',
                Self::Power => '^',
            }
        }

        /// Same operations as exmex's, so both evaluate identically.
        fn apply(self, left: f64, right: f64) -> f64 {
            match self {
                Self::Add => left + right,
                Self::Subtract => left - right,
                Self::Multiply => left * right,
                Self::Divide => left / right,
                Self::Power => left.powf(right),
            }
        }

        /// Binding strength (higher binds tighter) and whether it groups to the right.
        fn precedence(self, dialect: Dialect) -> (u8, bool) {
            match (self, dialect) {
                (Self::Add | Self::Subtract, _) => (1, false),
                (Self::Multiply, _) | (Self::Divide, Dialect::Paper) => (2, false),
                (Self::Divide, Dialect::Exmex) => (3, false),
                (Self::Power, Dialect::Paper) => (POWER_PRECEDENCE, true),
                (Self::Power, Dialect::Exmex) => (POWER_PRECEDENCE, false),
            }
        }
    }

    const POWER_PRECEDENCE: u8 = 4;

    /// A parsed formula.
    #[derive(Clone, Debug, PartialEq)]
    enum Ast {
        Number(f64),
        Time,
        Negate(Box<Ast>),
        Call(Function, Box<Ast>),
        Binary(BinaryOp, Box<Ast>, Box<Ast>),
    }

    impl Ast {
        fn contains_time(&self) -> bool {
            match self {
                Self::Number(_) => false,
                Self::Time => true,
                Self::Negate(operand) | Self::Call(_, operand) => operand.contains_time(),
                Self::Binary(_, left, right) => left.contains_time() || right.contains_time(),
            }
        }

        /// Evaluates directly; used only to fold constants at compile time.
        fn evaluate(&self, t: f64) -> f64 {
            match self {
                Self::Number(value) => *value,
                Self::Time => t,
                Self::Negate(operand) => -operand.evaluate(t),
                Self::Call(function, operand) => function.apply(operand.evaluate(t)),
                Self::Binary(op, left, right) => op.apply(left.evaluate(t), right.evaluate(t)),
            }
        }

        fn depth(&self) -> usize {
            match self {
                Self::Number(_) | Self::Time => 1,
                Self::Negate(operand) | Self::Call(_, operand) => 1 + operand.depth(),
                Self::Binary(_, left, right) => 1 + left.depth().max(right.depth()),
            }
        }

        /// Writes the formula in exmex's syntax with every binary operation
        /// parenthesised, so that none of exmex's precedence rules come into play.
        /// Signs and functions need no parentheses: in exmex they bind tightest.
        fn write_for_exmex(&self, out: &mut String) {
            match self {
                // Exmex reads only plain decimals; `Display` for f64 writes one that
                // parses back to the same value. Paper literals are never negative.
                Self::Number(value) => out.push_str(&value.to_string()),
                Self::Time => out.push_str("{t}"),
                Self::Negate(operand) => {
                    out.push('-');
                    operand.write_operand_for_exmex(out);
                }
                Self::Call(function, argument) => {
                    out.push_str(function.name());
                    out.push('(');
                    argument.write_for_exmex(out);
                    out.push(')');
                }
                Self::Binary(op, left, right) => {
                    left.write_operand_for_exmex(out);
                    out.push(op.symbol());
                    right.write_operand_for_exmex(out);
                }
            }
        }

        fn write_operand_for_exmex(&self, out: &mut String) {
            if let Self::Binary(..) = self {
                out.push('(');
                self.write_for_exmex(out);
                out.push(')');
            } else {
                self.write_for_exmex(out);
            }
        }
    }

    /// Regroups chains of `+`/`-` and of `*` into balanced trees, so that long sums
    /// and products (polynomials, Fourier series) nest logarithmically rather than
    /// linearly. Only the rounding of the result changes.
    fn balance(ast: Ast) -> Ast {
        match ast {
            Ast::Binary(BinaryOp::Add | BinaryOp::Subtract, ..) => {
                let mut terms = Vec::new();
                collect_terms(ast, false, &mut terms);
                balanced_sum(terms)
            }
            Ast::Binary(BinaryOp::Multiply, ..) => {
                let mut factors = Vec::new();
                collect_factors(ast, &mut factors);
                balanced_product(factors)
            }
            Ast::Binary(op, left, right) => {
                Ast::Binary(op, Box::new(balance(*left)), Box::new(balance(*right)))
            }
            Ast::Negate(operand) => Ast::Negate(Box::new(balance(*operand))),
            Ast::Call(function, argument) => Ast::Call(function, Box::new(balance(*argument))),
            Ast::Number(_) | Ast::Time => ast,
        }
    }

    /// Collects the terms of a sum with their signs (`true` for subtracted).
    fn collect_terms(ast: Ast, subtracted: bool, terms: &mut Vec<(bool, Ast)>) {
        match ast {
            Ast::Binary(BinaryOp::Add, left, right) => {
                collect_terms(*left, subtracted, terms);
                collect_terms(*right, subtracted, terms);
            }
            Ast::Binary(BinaryOp::Subtract, left, right) => {
                collect_terms(*left, subtracted, terms);
                collect_terms(*right, !subtracted, terms);
            }
            term => terms.push((subtracted, balance(term))),
        }
    }

    /// Sums `terms`, whose first term is added, as a balanced tree.
    fn balanced_sum(mut terms: Vec<(bool, Ast)>) -> Ast {
        debug_assert!(!terms[0].0, "a balanced sum starts with an added term");
        if terms.len() == 1 {
            return terms.pop().expect("one term").1;
        }
        let mut right = terms.split_off(terms.len() / 2);
        // left − (r₁ ∓ r₂ …) when the right half starts with a subtracted term.
        let op = if right[0].0 {
            for term in &mut right {
                term.0 = !term.0;
            }
            BinaryOp::Subtract
        } else {
            BinaryOp::Add
        };
        Ast::Binary(
            op,
            Box::new(balanced_sum(terms)),
            Box::new(balanced_sum(right)),
        )
    }

    fn collect_factors(ast: Ast, factors: &mut Vec<Ast>) {
        match ast {
            Ast::Binary(BinaryOp::Multiply, left, right) => {
                collect_factors(*left, factors);
                collect_factors(*right, factors);
            }
            factor => factors.push(balance(factor)),
        }
    }

    fn balanced_product(mut factors: Vec<Ast>) -> Ast {
        if factors.len() == 1 {
            return factors.pop().expect("one factor");
        }
        let right = factors.split_off(factors.len() / 2);
        Ast::Binary(
            BinaryOp::Multiply,
            Box::new(balanced_product(factors)),
            Box::new(balanced_product(right)),
        )
    }

    #[derive(Clone, Debug, PartialEq)]
    enum TokenKind {
        Number(f64),
        Name(String),
        /// `{name}`, exmex's way of writing a variable.
        BracedName(String),
        Open,
        Close,
        Operator(BinaryOp),
    }

    #[derive(Clone, Debug)]
    struct Token {
        kind: TokenKind,
        text: String,
        /// 1-based character column of the token's start.
        column: usize,
    }

    fn tokenize(text: &str, dialect: Dialect) -> Result<Vec<Token>, FormulaError> {
        let chars: Vec<char> = text.chars().collect();
        let mut tokens = Vec::new();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            let start = i;
            let digit_at = |j: usize| chars.get(j).is_some_and(char::is_ascii_digit);
            let kind = if c.is_whitespace() {
                i += 1;
                continue;
            } else if c.is_ascii_digit() || (c == '.' && digit_at(i + 1)) {
                while digit_at(i) {
                    i += 1;
                }
                if chars.get(i) == Some(&'.') {
                    i += 1;
                    while digit_at(i) {
                        i += 1;
                    }
                }
                if matches!(chars.get(i), Some('e' | 'E')) {
                    let sign = usize::from(matches!(chars.get(i + 1), Some('+' | '-')));
                    if digit_at(i + 1 + sign) {
                        i += 1 + sign;
                        while digit_at(i) {
                            i += 1;
                        }
                    }
                }
                let literal: String = chars[start..i].iter().collect();
                let value: f64 = literal.parse().map_err(|_| {
                    FormulaError::Syntax(format!(
                        "malformed number '{literal}' at column {}",
                        start + 1
                    ))
                })?;
                if !value.is_finite() && dialect == Dialect::Paper {
                    return Err(FormulaError::Syntax(format!(
                        "number '{literal}' at column {} is out of range",
                        start + 1
                    )));
                }
                TokenKind::Number(value)
            } else if c.is_alphabetic() || c == '_' {
                while chars
                    .get(i)
                    .is_some_and(|&c| c.is_alphanumeric() || c == '_')
                {
                    i += 1;
                }
                TokenKind::Name(chars[start..i].iter().collect())
            } else if c == '{' && dialect == Dialect::Exmex {
                let length = chars[start..]
                    .iter()
                    .position(|&c| c == '}')
                    .ok_or_else(|| {
                        FormulaError::Syntax(format!(
                            "missing '}}' for '{{' at column {}",
                            start + 1
                        ))
                    })?;
                i += length + 1;
                TokenKind::BracedName(chars[start + 1..i - 1].iter().collect())
            } else {
                i += 1;
                match c {
                    '(' => TokenKind::Open,
                    ')' => TokenKind::Close,
                    '+' => TokenKind::Operator(BinaryOp::Add),
                    // Typographic minus signs, as copied from typeset papers.
                    '-' | '\u{2212}' | '\u{2013}' => TokenKind::Operator(BinaryOp::Subtract),
                    '*' | '\u{d7}' | '\u{b7}' | '\u{22c5}' => {
                        TokenKind::Operator(BinaryOp::Multiply)
                    }
                    '/' => TokenKind::Operator(BinaryOp::Divide),
                    '^' => TokenKind::Operator(BinaryOp::Power),
                    _ => {
                        return Err(FormulaError::Syntax(format!(
                            "unexpected character '{c}' at column {}",
                            start + 1
                        )));
                    }
                }
            };
            tokens.push(Token {
                kind,
                text: chars[start..i].iter().collect(),
                column: start + 1,
            });
        }
        Ok(tokens)
    }

    /// Parses `text` following `dialect`.
    fn parse(text: &str, dialect: Dialect) -> Result<Ast, FormulaError> {
        let mut parser = Parser {
            tokens: tokenize(text, dialect)?,
            next: 0,
            active_calls: 0,
            dialect,
            depth_limit: match dialect {
                Dialect::Paper => PAPER_DEPTH_LIMIT,
                Dialect::Exmex => DERIVATIVE_DEPTH_LIMIT,
            },
        };
        let parsed = parser.expression(0)?;
        match parser.peek() {
            None => Ok(parsed.ast),
            Some(token) if token.kind == TokenKind::Close => Err(FormulaError::Syntax(format!(
                "unmatched ')' at column {}",
                token.column
            ))),
            Some(token) => Err(FormulaError::Syntax(format!(
                "missing operator before '{}' at column {}",
                token.text, token.column
            ))),
        }
    }

    /// A subtree with its depth, tracked while parsing so that deep input is
    /// rejected before any recursive pass runs over it.
    struct Parsed {
        ast: Ast,
        depth: usize,
    }

    /// Precedence climbing over the tokens.
    struct Parser {
        tokens: Vec<Token>,
        next: usize,
        /// Nested `expression`/`prefixed` calls in progress, bounded so that
        /// pathological input (thousands of opening parentheses) cannot exhaust the
        /// stack before the depth of the tree is known.
        active_calls: usize,
        dialect: Dialect,
        depth_limit: usize,
    }

    impl Parser {
        fn peek(&self) -> Option<&Token> {
            self.tokens.get(self.next)
        }

        fn advance(&mut self) -> Option<Token> {
            let token = self.tokens.get(self.next).cloned();
            self.next += 1;
            token
        }

        fn node(&self, ast: Ast, children_depth: usize) -> Result<Parsed, FormulaError> {
            let depth = children_depth + 1;
            if depth > self.depth_limit {
                return Err(FormulaError::TooDeep(self.depth_limit));
            }
            Ok(Parsed { ast, depth })
        }

        /// Runs `parse` one recursion level deeper, refusing to go past the limit.
        fn nested(
            &mut self,
            parse: impl FnOnce(&mut Self) -> Result<Parsed, FormulaError>,
        ) -> Result<Parsed, FormulaError> {
            // Every level of the tree or of parentheses costs at most two calls.
            if self.active_calls >= 2 * self.depth_limit + 2 {
                return Err(FormulaError::TooDeep(self.depth_limit));
            }
            self.active_calls += 1;
            let parsed = parse(self);
            self.active_calls -= 1;
            parsed
        }

        /// Parses operands joined by binary operators binding at least as tightly as
        /// `min_precedence`.
        fn expression(&mut self, min_precedence: u8) -> Result<Parsed, FormulaError> {
            self.nested(|parser| parser.binary_chain(min_precedence))
        }

        fn binary_chain(&mut self, min_precedence: u8) -> Result<Parsed, FormulaError> {
            let mut left = self.prefixed()?;
            while let Some(TokenKind::Operator(op)) = self.peek().map(|token| &token.kind) {
                let op = *op;
                let (precedence, groups_right) = op.precedence(self.dialect);
                if precedence < min_precedence {
                    break;
                }
                self.advance();
                let right = self.expression(if groups_right {
                    precedence
                } else {
                    precedence + 1
                })?;
                let depth = left.depth.max(right.depth);
                left = self.node(
                    Ast::Binary(op, Box::new(left.ast), Box::new(right.ast)),
                    depth,
                )?;
            }
            Ok(left)
        }

        /// Parses an operand with its leading signs (and, in exmex's dialect, the
        /// functions applied to it).
        fn prefixed(&mut self) -> Result<Parsed, FormulaError> {
            self.nested(Self::prefixed_operand)
        }

        fn prefixed_operand(&mut self) -> Result<Parsed, FormulaError> {
            let Some(token) = self.peek().cloned() else {
                return Err(FormulaError::Syntax(
                    "the expression ends where a value is expected".to_owned(),
                ));
            };
            // In papers a sign applies to a whole power (`-t^2` is `-(t^2)`); in
            // exmex's output it applies to the next operand only.
            let operand = |parser: &mut Self| match parser.dialect {
                Dialect::Paper => parser.expression(POWER_PRECEDENCE),
                Dialect::Exmex => parser.prefixed(),
            };
            match &token.kind {
                TokenKind::Operator(BinaryOp::Subtract) => {
                    self.advance();
                    let operand = operand(self)?;
                    self.node(Ast::Negate(Box::new(operand.ast)), operand.depth)
                }
                TokenKind::Operator(BinaryOp::Add) => {
                    self.advance();
                    operand(self)
                }
                TokenKind::Name(name) if self.dialect == Dialect::Exmex => {
                    match Function::from_name(name) {
                        Some(function) => {
                            self.advance();
                            let operand = self.prefixed()?;
                            self.node(Ast::Call(function, Box::new(operand.ast)), operand.depth)
                        }
                        None => self.primary(),
                    }
                }
                _ => self.primary(),
            }
        }

        fn primary(&mut self) -> Result<Parsed, FormulaError> {
            let Some(token) = self.advance() else {
                return Err(FormulaError::Syntax(
                    "the expression ends where a value is expected".to_owned(),
                ));
            };
            match &token.kind {
                TokenKind::Number(value) => self.node(Ast::Number(*value), 0),
                TokenKind::Open => self.parenthesised(&token),
                TokenKind::Name(name) => self.named(name, &token),
                TokenKind::BracedName(name) if name == "t" => self.node(Ast::Time, 0),
                TokenKind::BracedName(name) => Err(FormulaError::UnknownVariable(name.clone())),
                TokenKind::Close | TokenKind::Operator(_) => Err(FormulaError::Syntax(format!(
                    "expected a value before '{}' at column {}",
                    token.text, token.column
                ))),
            }
        }

        /// Parses the rest of a group whose `(` was `open`.
        fn parenthesised(&mut self, open: &Token) -> Result<Parsed, FormulaError> {
            let inner = self.expression(0)?;
            match self.advance() {
                Some(Token {
                    kind: TokenKind::Close,
                    ..
                }) => Ok(inner),
                _ => Err(FormulaError::Syntax(format!(
                    "missing ')' for '(' at column {}",
                    open.column
                ))),
            }
        }

        fn named(&mut self, name: &str, token: &Token) -> Result<Parsed, FormulaError> {
            let constant = match (name, self.dialect) {
                ("t", _) => return self.node(Ast::Time, 0),
                ("pi" | "PI" | "π", _) => Some(std::f64::consts::PI),
                ("e" | "E", _) => Some(std::f64::consts::E),
                ("tau" | "TAU" | "τ", _) => Some(std::f64::consts::TAU),
                ("NaN", Dialect::Exmex) => Some(f64::NAN),
                ("inf", Dialect::Exmex) => Some(f64::INFINITY),
                _ => None,
            };
            if let Some(value) = constant {
                return self.node(Ast::Number(value), 0);
            }
            let called = self.peek().is_some_and(|next| next.kind == TokenKind::Open);
            match Function::from_name(name) {
                Some(function) if called => {
                    let open = self.advance().expect("peeked an opening parenthesis");
                    let argument = self.parenthesised(&open)?;
                    self.node(Ast::Call(function, Box::new(argument.ast)), argument.depth)
                }
                Some(_) => Err(FormulaError::Syntax(format!(
                    "function '{name}' at column {} must be followed by '('",
                    token.column
                ))),
                None if called => Err(FormulaError::UnsupportedFunction(name.to_owned())),
                None => Err(FormulaError::UnknownVariable(name.to_owned())),
            }
        }
    }

    /// Exmex's forms of `position` and of its first and second derivative.
    fn differentiate_twice(position: &Ast) -> Result<[FlatEx<f64>; 3], FormulaError> {
        let exmex_failure =
            |error: exmex::ExError| FormulaError::Differentiation(error.to_string());
        let mut text = String::new();
        position.write_for_exmex(&mut text);
        let exmex_position = FlatEx::<f64>::parse(&text).map_err(exmex_failure)?;
        let exmex_velocity = exmex_position.clone().partial(0).map_err(exmex_failure)?;
        let exmex_acceleration = exmex_velocity.clone().partial(0).map_err(exmex_failure)?;
        Ok([exmex_position, exmex_velocity, exmex_acceleration])
    }

    /// Parses exmex's printed form of a derivative.
    fn read_back(derivative: &FlatEx<f64>) -> Result<Ast, FormulaError> {
        parse(derivative.unparse(), Dialect::Exmex).map_err(|error| match error {
            FormulaError::TooDeep(limit) => FormulaError::TooDeep(limit),
            other => FormulaError::Differentiation(format!(
                "internal error: cannot read back derivative '{}': {other:?}",
                derivative.unparse()
            )),
        })
    }

    /// Guards against misreading exmex: each compiled program must agree with exmex's
    /// own evaluation of the same formula.
    fn check_against_exmex(
        programs: &[Program; 3],
        exmex_forms: &[FlatEx<f64>; 3],
    ) -> Result<(), FormulaError> {
        for (order, (program, exmex_form)) in programs.iter().zip(exmex_forms).enumerate() {
            for t in CHECK_TIMES {
                let expected = exmex_form
                    .eval_relaxed(&[t])
                    .map_err(|error| FormulaError::Differentiation(error.to_string()))?;
                let actual = program.evaluate(t);
                if !agree(expected, actual) {
                    return Err(FormulaError::Differentiation(format!(
                        "internal error: derivative of order {order} gives {actual} at t = {t}, \
                         but exmex's form '{}' gives {expected}",
                        exmex_form.unparse()
                    )));
                }
            }
        }
        Ok(())
    }

    fn agree(a: f64, b: f64) -> bool {
        if a.is_nan() || b.is_nan() {
            a.is_nan() && b.is_nan()
        } else if a.is_infinite() || b.is_infinite() {
            a == b
        } else {
            (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
        }
    }

    #[derive(Clone, Copy, Debug, PartialEq)]
    enum Instruction {
        Constant(f64),
        Time,
        Negate,
        Call(Function),
        /// Pops the right operand, then the left one, pushes the result.
        Binary(BinaryOp),
        /// Like `Binary`, for operands pushed in the opposite order.
        BinarySwapped(BinaryOp),
    }

    /// A formula compiled to postfix instructions over a fixed-size stack, so that
    /// evaluation needs no heap.
    #[derive(Clone, Debug, PartialEq)]
    pub(super) struct Program {
        instructions: Box<[Instruction]>,
    }

    impl Program {
        fn compile(ast: &Ast) -> Result<Self, FormulaError> {
            let folded = fold_constants(ast);
            if stack_need(&folded) > STACK_SLOTS {
                return Err(FormulaError::TooDeep(STACK_SLOTS));
            }
            let mut instructions = Vec::new();
            emit(&folded, &mut instructions);
            Ok(Self {
                instructions: instructions.into_boxed_slice(),
            })
        }

        pub(super) fn evaluate(&self, t: f64) -> f64 {
            let mut stack = [0.0_f64; STACK_SLOTS];
            let mut len = 0;
            for instruction in &self.instructions {
                match *instruction {
                    Instruction::Constant(value) => {
                        stack[len] = value;
                        len += 1;
                    }
                    Instruction::Time => {
                        stack[len] = t;
                        len += 1;
                    }
                    Instruction::Negate => stack[len - 1] = -stack[len - 1],
                    Instruction::Call(function) => stack[len - 1] = function.apply(stack[len - 1]),
                    Instruction::Binary(op) => {
                        len -= 1;
                        stack[len - 1] = op.apply(stack[len - 1], stack[len]);
                    }
                    Instruction::BinarySwapped(op) => {
                        len -= 1;
                        stack[len - 1] = op.apply(stack[len], stack[len - 1]);
                    }
                }
            }
            stack[0]
        }
    }

    /// Replaces subtrees without `t` by their value, computed with the same
    /// operations evaluation would use.
    fn fold_constants(ast: &Ast) -> Ast {
        if !ast.contains_time() {
            return Ast::Number(ast.evaluate(0.0));
        }
        match ast {
            Ast::Number(_) | Ast::Time => ast.clone(),
            Ast::Negate(operand) => Ast::Negate(Box::new(fold_constants(operand))),
            Ast::Call(function, operand) => Ast::Call(*function, Box::new(fold_constants(operand))),
            Ast::Binary(op, left, right) => Ast::Binary(
                *op,
                Box::new(fold_constants(left)),
                Box::new(fold_constants(right)),
            ),
        }
    }

    /// Stack slots needed when the operand needing more is evaluated first.
    fn stack_need(ast: &Ast) -> usize {
        match ast {
            Ast::Number(_) | Ast::Time => 1,
            Ast::Negate(operand) | Ast::Call(_, operand) => stack_need(operand),
            Ast::Binary(_, left, right) => {
                let (left, right) = (stack_need(left), stack_need(right));
                if left == right {
                    left + 1
                } else {
                    left.max(right)
                }
            }
        }
    }

    fn emit(ast: &Ast, out: &mut Vec<Instruction>) {
        match ast {
            Ast::Number(value) => out.push(Instruction::Constant(*value)),
            Ast::Time => out.push(Instruction::Time),
            Ast::Negate(operand) => {
                emit(operand, out);
                out.push(Instruction::Negate);
            }
            Ast::Call(function, operand) => {
                emit(operand, out);
                out.push(Instruction::Call(*function));
            }
            Ast::Binary(op, left, right) => {
                if stack_need(right) > stack_need(left) {
                    emit(right, out);
                    emit(left, out);
                    out.push(Instruction::BinarySwapped(*op));
                } else {
                    emit(left, out);
                    emit(right, out);
                    out.push(Instruction::Binary(*op));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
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
            r#"unknown variable 'x' in expression "x+1" (only t is allowed)"#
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
    fn deep_nesting_is_rejected() {
        let text = format!("{}t{}", "(".repeat(40), ")".repeat(40));
        assert!(ExpressionTrajectory::parse(&text).is_ok());
        let text = format!("{}t{}", "sin(".repeat(40), ")".repeat(40));
        assert!(matches!(
            parse_error(&text),
            TrajectoryError::TooDeeplyNested { limit: 32, .. }
        ));
        let text = format!("{}t", "(".repeat(100_000));
        assert!(matches!(
            parse_error(&text),
            TrajectoryError::TooDeeplyNested { limit: 256, .. }
        ));
        let text = vec!["t"; 300].join("+");
        assert!(matches!(
            parse_error(&text),
            TrajectoryError::TooDeeplyNested { limit: 256, .. }
        ));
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
        let depth = 20;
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

    #[test]
    fn constant_holds_position() {
        let hold = ConstantTrajectory(-0.25);
        for t in TIMES {
            assert_eq!(
                hold.evaluate(t),
                DesiredState {
                    position: -0.25,
                    velocity: 0.0,
                    acceleration: 0.0
                }
            );
        }
    }

    #[test]
    fn closure_is_called_and_debug_prints() {
        let offset = 0.5;
        let swing = ClosureTrajectory::new(move |t: f64| DesiredState {
            position: offset + t.sin(),
            velocity: t.cos(),
            acceleration: -t.sin(),
        });
        assert_eq!(swing.evaluate(0.0).position, 0.5);
        assert_eq!(swing.evaluate(0.0).velocity, 1.0);
        assert_eq!(format!("{swing:?}"), "ClosureTrajectory { .. }");
    }

    #[test]
    fn trajectories_work_as_trait_objects() {
        let joints: Vec<Box<dyn JointTrajectory>> = vec![
            Box::new(ConstantTrajectory(1.0)),
            Box::new(ExpressionTrajectory::parse("2*t").unwrap()),
            Box::new(SampledTrajectory::new(&[0.0, 1.0], &[0.0, 3.0]).unwrap()),
            Box::new(ClosureTrajectory::new(|t: f64| DesiredState {
                position: t,
                ..DesiredState::default()
            })),
        ];
        let positions: Vec<f64> = joints.iter().map(|j| j.evaluate(0.5).position).collect();
        assert_eq!(positions, [1.0, 1.0, 1.5, 0.5]);
    }

    fn cubic(t: f64) -> f64 {
        t * t * t - 2.0 * t * t + 0.5 * t + 1.0
    }

    fn cubic_spline(samples: usize) -> SampledTrajectory {
        let times: Vec<f64> = (0..samples)
            .map(|i| 2.0 * i as f64 / (samples - 1) as f64)
            .collect();
        let positions: Vec<f64> = times.iter().map(|&t| cubic(t)).collect();
        SampledTrajectory::new(&times, &positions).unwrap()
    }

    #[test]
    fn spline_passes_through_samples() {
        let times = [0.0, 0.4, 1.0, 1.7, 3.0];
        let positions = [0.2, -0.1, 0.5, 0.45, 1.0];
        let spline = SampledTrajectory::new(&times, &positions).unwrap();
        for (&t, &q) in times.iter().zip(&positions) {
            assert_close(
                spline.evaluate(t).position,
                q,
                1e-12,
                &format!("sample at {t}"),
            );
        }
        assert_eq!(spline.start_time(), 0.0);
        assert_eq!(spline.end_time(), 3.0);
    }

    #[test]
    fn spline_reproduces_a_cubic_in_the_interior() {
        let spline = cubic_spline(41);
        // The natural end condition (zero acceleration) differs from the cubic's, an
        // error that decays quickly away from the ends.
        for i in 0..=20 {
            let t = 0.5 + i as f64 * 0.05;
            let got = spline.evaluate(t);
            assert_close(got.position, cubic(t), 1e-6, &format!("position at {t}"));
            assert_close(
                got.velocity,
                3.0 * t * t - 4.0 * t + 0.5,
                1e-4,
                &format!("velocity at {t}"),
            );
            assert_close(
                got.acceleration,
                6.0 * t - 4.0,
                1e-2,
                &format!("acceleration at {t}"),
            );
        }
    }

    #[test]
    fn spline_reproduces_a_line_exactly() {
        let times = [0.0, 0.5, 2.0, 2.2];
        let positions: Vec<f64> = times.iter().map(|t| 1.0 - 0.5 * t).collect();
        let spline = SampledTrajectory::new(&times, &positions).unwrap();
        for t in [0.1, 0.9, 2.1] {
            let got = spline.evaluate(t);
            assert_close(got.position, 1.0 - 0.5 * t, 1e-12, "position");
            assert_close(got.velocity, -0.5, 1e-12, "velocity");
            assert_close(got.acceleration, 0.0, 1e-12, "acceleration");
        }
    }

    #[test]
    fn spline_derivatives_are_continuous_at_samples() {
        let times = [0.0, 0.4, 1.0, 1.7, 3.0];
        let positions = [0.2, -0.1, 0.5, 0.45, 1.0];
        let spline = SampledTrajectory::new(&times, &positions).unwrap();
        let epsilon = 1e-9;
        for &t in &times[1..times.len() - 1] {
            let before = spline.evaluate(t - epsilon);
            let after = spline.evaluate(t + epsilon);
            assert_close(before.position, after.position, 1e-8, "position");
            assert_close(before.velocity, after.velocity, 1e-7, "velocity");
            assert_close(
                before.acceleration,
                after.acceleration,
                1e-6,
                "acceleration",
            );
        }
        // Natural end condition.
        assert_close(spline.evaluate(0.0).acceleration, 0.0, 1e-12, "start");
        assert_close(spline.evaluate(3.0).acceleration, 0.0, 1e-12, "end");
    }

    #[test]
    fn spline_derivatives_match_differences() {
        let spline = cubic_spline(9);
        let h = 1e-6;
        for t in [0.1, 0.77, 1.5, 1.93] {
            let at = |t| spline.evaluate(t);
            let velocity = (at(t + h).position - at(t - h).position) / (2.0 * h);
            let acceleration = (at(t + h).velocity - at(t - h).velocity) / (2.0 * h);
            assert_close(at(t).velocity, velocity, 1e-6, "velocity");
            assert_close(at(t).acceleration, acceleration, 1e-5, "acceleration");
        }
    }

    #[test]
    fn spline_holds_outside_its_range() {
        let spline = SampledTrajectory::new(&[1.0, 2.0, 4.0], &[3.0, 5.0, 4.0]).unwrap();
        let rest = |position| DesiredState {
            position,
            velocity: 0.0,
            acceleration: 0.0,
        };
        assert_eq!(spline.evaluate(0.0), rest(3.0));
        assert_eq!(spline.evaluate(-1e9), rest(3.0));
        assert_eq!(spline.evaluate(4.5), rest(4.0));
        assert_eq!(spline.evaluate(f64::INFINITY), rest(4.0));
        assert!(spline.evaluate(f64::NAN).position.is_nan());
    }

    #[test]
    fn two_samples_interpolate_linearly() {
        let spline = SampledTrajectory::new(&[0.0, 2.0], &[1.0, 2.0]).unwrap();
        let middle = spline.evaluate(1.0);
        assert_close(middle.position, 1.5, 1e-15, "position");
        assert_close(middle.velocity, 0.5, 1e-15, "velocity");
        assert_eq!(middle.acceleration, 0.0);
    }

    #[test]
    fn bad_samples_are_rejected() {
        assert_eq!(
            SampledTrajectory::new(&[0.0, 1.0], &[0.0]).unwrap_err(),
            TrajectoryError::SampleCountMismatch {
                times: 2,
                positions: 1
            }
        );
        assert_eq!(
            SampledTrajectory::new(&[0.0], &[0.0]).unwrap_err(),
            TrajectoryError::TooFewSamples { count: 1 }
        );
        assert_eq!(
            SampledTrajectory::new(&[], &[]).unwrap_err(),
            TrajectoryError::TooFewSamples { count: 0 }
        );
        assert!(matches!(
            SampledTrajectory::new(&[0.0, f64::NAN], &[0.0, 1.0]).unwrap_err(),
            TrajectoryError::NonFiniteSample { index: 1, .. }
        ));
        assert!(matches!(
            SampledTrajectory::new(&[0.0, 1.0], &[f64::INFINITY, 1.0]).unwrap_err(),
            TrajectoryError::NonFiniteSample { index: 0, .. }
        ));
        assert_eq!(
            SampledTrajectory::new(&[0.0, 1.0, 1.0], &[0.0, 1.0, 2.0]).unwrap_err(),
            TrajectoryError::NonIncreasingTimes {
                index: 2,
                time: 1.0,
                previous: 1.0
            }
        );
        assert!(matches!(
            SampledTrajectory::new(&[0.0, 2.0, 1.0], &[0.0, 1.0, 2.0]).unwrap_err(),
            TrajectoryError::NonIncreasingTimes { index: 2, .. }
        ));
    }
}
