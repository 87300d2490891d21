//! Operator-precedence parsing without recursion: one loop over the tokens with an explicit stack of
//! waiting operations, writing the postfix program as operands and operators complete.
//!
//! Precedence, loosest first: `+ -`, then `* /` (both grouping to the left), then a leading sign,
//! then `^` (grouping to the right). So `-t^2` is `-(t²)`, `2^3^2` is `2^9` and `2^-t` is `2^(-t)`.

use super::lexer::{Lexer, Token, TokenKind};
use super::program::{Program, ProgramBuilder};
use super::{BinaryOp, FormulaError, Function, NESTING_LIMIT, shown};

/// An operation waiting for (the rest of) its operands.
#[derive(Clone, Copy, Debug)]
enum Waiting {
    /// An open parenthesis at this column.
    Group { column: usize },
    /// A function whose argument's `(` is at this column.
    Call { function: Function, column: usize },
    /// A leading minus sign.
    Negate,
    /// A binary operator whose left operand is complete.
    Binary(BinaryOp),
}

impl Waiting {
    /// Binding strength of an operator (higher binds tighter); `None` for groups.
    fn precedence(self) -> Option<u8> {
        match self {
            Self::Group { .. } | Self::Call { .. } => None,
            Self::Binary(op) => Some(binary_precedence(op)),
            Self::Negate => Some(NEGATE_PRECEDENCE),
        }
    }
}

/// A sign binds looser than `^` and tighter than `*` and `/`.
const NEGATE_PRECEDENCE: u8 = 3;

fn binary_precedence(op: BinaryOp) -> u8 {
    match op {
        BinaryOp::Add | BinaryOp::Subtract => 1,
        BinaryOp::Multiply | BinaryOp::Divide => 2,
        BinaryOp::Power => 4,
    }
}

/// Parses `text` into a program.
pub(super) fn parse(text: &str) -> Result<Program, FormulaError> {
    let mut parser = Parser {
        lexer: Lexer::new(text),
        peeked: None,
        waiting: Vec::new(),
        program: ProgramBuilder::default(),
    };
    parser.run()?;
    let end = parser.lexer.end_column();
    let program = parser.program.finish();
    if program.fits_stack() {
        Ok(program)
    } else {
        Err(FormulaError::TooDeep { column: end })
    }
}

struct Parser<'a> {
    lexer: Lexer<'a>,
    peeked: Option<Token<'a>>,
    waiting: Vec<Waiting>,
    program: ProgramBuilder,
}

impl<'a> Parser<'a> {
    fn next(&mut self) -> Result<Option<Token<'a>>, FormulaError> {
        match self.peeked.take() {
            Some(token) => Ok(Some(token)),
            None => self.lexer.next_token(),
        }
    }

    fn peek(&mut self) -> Result<Option<Token<'a>>, FormulaError> {
        if self.peeked.is_none() {
            self.peeked = self.lexer.next_token()?;
        }
        Ok(self.peeked)
    }

    /// Alternates between reading an operand (with its leading signs and opening parentheses) and
    /// reading what follows it (an operator, a closing parenthesis or the end).
    fn run(&mut self) -> Result<(), FormulaError> {
        loop {
            self.operand()?;
            if self.after_operand()? {
                return Ok(());
            }
        }
    }

    fn wait(&mut self, waiting: Waiting, column: usize) -> Result<(), FormulaError> {
        if self.waiting.len() >= NESTING_LIMIT {
            return Err(FormulaError::TooDeep { column });
        }
        self.waiting.push(waiting);
        Ok(())
    }

    /// Reads signs and opening parentheses up to and including one value.
    fn operand(&mut self) -> Result<(), FormulaError> {
        loop {
            let Some(token) = self.next()? else {
                return Err(FormulaError::Syntax {
                    column: self.lexer.end_column(),
                    message: "the expression ends where a value is expected".to_owned(),
                });
            };
            match token.kind {
                TokenKind::Number(value) => {
                    self.program.constant(value);
                    return Ok(());
                }
                TokenKind::Name(name) => {
                    if self.name(name, token)? {
                        return Ok(());
                    }
                }
                TokenKind::Open => self.wait(
                    Waiting::Group {
                        column: token.column,
                    },
                    token.column,
                )?,
                TokenKind::Operator(BinaryOp::Subtract) => {
                    self.wait(Waiting::Negate, token.column)?;
                }
                TokenKind::Operator(BinaryOp::Add) => {}
                TokenKind::Close | TokenKind::Operator(_) => {
                    return Err(FormulaError::Syntax {
                        column: token.column,
                        message: format!(
                            "expected a value before '{}' at column {}",
                            token.text, token.column
                        ),
                    });
                }
            }
        }
    }

    /// A name where a value is expected: `t`, a constant (a value: `true`) or a function followed by
    /// its `(` (its argument is still to come: `false`).
    fn name(&mut self, name: &str, token: Token<'a>) -> Result<bool, FormulaError> {
        let constant = match name {
            "t" => {
                self.program.time();
                return Ok(true);
            }
            "pi" | "PI" | "π" => Some(std::f64::consts::PI),
            "e" | "E" => Some(std::f64::consts::E),
            "tau" | "TAU" | "τ" => Some(std::f64::consts::TAU),
            _ => None,
        };
        if let Some(value) = constant {
            self.program.constant(value);
            return Ok(true);
        }
        let open = self
            .peek()?
            .filter(|next| next.kind == TokenKind::Open)
            .map(|open| open.column);
        let column = token.column;
        match (Function::from_name(name), open) {
            (Some(function), Some(open)) => {
                self.peeked = None;
                self.wait(
                    Waiting::Call {
                        function,
                        column: open,
                    },
                    column,
                )?;
                Ok(false)
            }
            (Some(_), None) => Err(FormulaError::Syntax {
                column,
                message: format!("function '{name}' at column {column} must be followed by '('"),
            }),
            (None, Some(_)) => Err(FormulaError::UnsupportedFunction {
                column,
                name: shown(name),
            }),
            (None, None) => Err(FormulaError::UnknownVariable {
                column,
                name: shown(name),
            }),
        }
    }

    /// Reads what follows a complete operand; `true` at the end of the formula.
    fn after_operand(&mut self) -> Result<bool, FormulaError> {
        loop {
            let Some(token) = self.next()? else {
                self.finish_all()?;
                return Ok(true);
            };
            match token.kind {
                TokenKind::Operator(op) => {
                    let precedence = binary_precedence(op);
                    let groups_right = op == BinaryOp::Power;
                    self.complete_while(|waiting| {
                        precedence < waiting || (precedence == waiting && !groups_right)
                    });
                    self.wait(Waiting::Binary(op), token.column)?;
                    return Ok(false);
                }
                TokenKind::Close => self.close_group(token)?,
                TokenKind::Number(_) | TokenKind::Name(_) | TokenKind::Open => {
                    return Err(FormulaError::Syntax {
                        column: token.column,
                        message: format!(
                            "missing operator before '{}' at column {}",
                            shown(token.text),
                            token.column
                        ),
                    });
                }
            }
        }
    }

    /// Writes the waiting operators whose precedence satisfies `done`, innermost first, up to the
    /// innermost open group.
    fn complete_while(&mut self, done: impl Fn(u8) -> bool) {
        while let Some(&top) = self.waiting.last() {
            match top.precedence() {
                Some(precedence) if done(precedence) => {
                    self.waiting.pop();
                    self.emit(top);
                }
                _ => break,
            }
        }
    }

    fn emit(&mut self, waiting: Waiting) {
        match waiting {
            Waiting::Negate => self.program.negate(),
            Waiting::Binary(op) => self.program.binary(op),
            Waiting::Call { function, .. } => self.program.call(function),
            Waiting::Group { .. } => {}
        }
    }

    /// A `)`: completes the innermost group (and calls its function).
    fn close_group(&mut self, close: Token<'a>) -> Result<(), FormulaError> {
        self.complete_while(|_| true);
        match self.waiting.pop() {
            Some(group @ (Waiting::Group { .. } | Waiting::Call { .. })) => {
                self.emit(group);
                Ok(())
            }
            _ => Err(FormulaError::Syntax {
                column: close.column,
                message: format!("unmatched ')' at column {}", close.column),
            }),
        }
    }

    /// The end of the formula: completes every waiting operator; an open group is an error.
    fn finish_all(&mut self) -> Result<(), FormulaError> {
        self.complete_while(|_| true);
        match self.waiting.last() {
            Some(Waiting::Group { column } | Waiting::Call { column, .. }) => {
                Err(FormulaError::Syntax {
                    column: *column,
                    message: format!("missing ')' for '(' at column {column}"),
                })
            }
            _ => Ok(()),
        }
    }
}
