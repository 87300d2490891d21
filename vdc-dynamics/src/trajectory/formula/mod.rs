//! The formula language of [`ExpressionTrajectory`](super::ExpressionTrajectory): a lexer, a parser
//! that writes a postfix [`Program`] directly, and the second-order jets the program runs on.
//!
//! The parser is a loop over the tokens with an explicit operator stack (no recursion), so flat sums
//! and products of any length cost two stack entries, and only real nesting — parentheses, function
//! calls, signs, right-grouping powers — counts against [`NESTING_LIMIT`].

mod jet;
mod lexer;
mod parser;
mod program;
#[cfg(test)]
mod tests;

pub(crate) use program::Program;

use super::TrajectoryError;

/// Deepest nesting accepted: at most this many operations may wait for their operands at once. Every
/// open parenthesis, function call, sign and operator still waiting for its right-hand side counts
/// one; a flat sum or product, however long, needs at most two.
pub const NESTING_LIMIT: usize = 256;

/// Longest excerpt of a formula quoted in an error message, in characters.
pub(super) const EXCERPT_CHARS: usize = 80;

/// Parses `text` and compiles it to a program evaluating `q`, `q̇` and `q̈` together.
pub(super) fn compile(text: &str) -> Result<Program, FormulaError> {
    parser::parse(text)
}

/// The functions a formula may call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Function {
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
    /// Every function, in the order the documentation lists them.
    pub(crate) const ALL: [Function; 18] = [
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

    /// The name a formula calls it by.
    pub(crate) fn name(self) -> &'static str {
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
}

/// The binary operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BinaryOp {
    Add,
    Subtract,
    Multiply,
    Divide,
    Power,
}

/// What went wrong, with the column it went wrong at, before it is tied to the formula's text.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum FormulaError {
    Syntax { column: usize, message: String },
    UnknownVariable { column: usize, name: String },
    UnsupportedFunction { column: usize, name: String },
    TooDeep { column: usize },
}

impl FormulaError {
    fn syntax(column: usize, message: String) -> Self {
        Self::Syntax { column, message }
    }

    /// The public error, quoting at most [`EXCERPT_CHARS`] characters of `text` around the fault.
    pub(super) fn for_expression(self, text: &str) -> TrajectoryError {
        match self {
            Self::Syntax { column, message } => TrajectoryError::Syntax {
                expression: excerpt(text, column),
                message,
            },
            Self::UnknownVariable { column, name } => TrajectoryError::UnknownVariable {
                expression: excerpt(text, column),
                name,
                column,
            },
            Self::UnsupportedFunction { column, name } => TrajectoryError::UnsupportedFunction {
                expression: excerpt(text, column),
                name,
                column,
            },
            Self::TooDeep { column } => TrajectoryError::TooDeeplyNested {
                expression: excerpt(text, column),
                limit: NESTING_LIMIT,
                column,
            },
        }
    }
}

/// Longest token (name or number) quoted in a message, in characters.
const TOKEN_CHARS: usize = 32;

/// A token as a message quotes it: at most [`TOKEN_CHARS`] characters, `…` marking a cut.
pub(super) fn shown(token: &str) -> String {
    match token.char_indices().nth(TOKEN_CHARS) {
        Some((cut, _)) => format!("{}…", &token[..cut]),
        None => token.to_owned(),
    }
}

/// At most [`EXCERPT_CHARS`] characters of `text` around the 1-based character `column`, with `…`
/// where the text was cut. Control characters are kept: messages quote excerpts with `{:?}`, which
/// escapes them.
pub(super) fn excerpt(text: &str, column: usize) -> String {
    let length = text.chars().count();
    if length <= EXCERPT_CHARS {
        return text.to_owned();
    }
    // The window holds the fault a third of the way in: what led to it matters more than what follows.
    let window = EXCERPT_CHARS - 2;
    let first = column
        .saturating_sub(1)
        .saturating_sub(window / 3)
        .min(length - window);
    let last = first + window;
    let byte = |index: usize| {
        text.char_indices()
            .nth(index)
            .map_or(text.len(), |(b, _)| b)
    };
    let (start, end) = (byte(first), byte(last));
    format!(
        "{}{}{}",
        if first > 0 { "…" } else { "" },
        &text[start..end],
        if last < length { "…" } else { "" }
    )
}
