//! Splits a formula into tokens, one at a time, each with the column where it starts.

use super::{BinaryOp, FormulaError, shown};

/// What a token is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum TokenKind<'a> {
    Number(f64),
    /// A variable, constant or function name.
    Name(&'a str),
    Open,
    Close,
    Operator(BinaryOp),
}

/// One token with its text and its 1-based character column.
#[derive(Clone, Copy, Debug)]
pub(super) struct Token<'a> {
    pub(super) kind: TokenKind<'a>,
    pub(super) text: &'a str,
    pub(super) column: usize,
}

/// Reads tokens from a formula, front to back.
pub(super) struct Lexer<'a> {
    text: &'a str,
    /// Byte offset of the next unread character.
    offset: usize,
    /// 1-based character column of the next unread character.
    column: usize,
}

impl<'a> Lexer<'a> {
    pub(super) fn new(text: &'a str) -> Self {
        Self {
            text,
            offset: 0,
            column: 1,
        }
    }

    /// The column just past the last character: where the formula ends.
    pub(super) fn end_column(&self) -> usize {
        self.column
    }

    fn peek_char(&self) -> Option<char> {
        self.text[self.offset..].chars().next()
    }

    fn take_while(&mut self, keep: impl Fn(char) -> bool) {
        while let Some(c) = self.peek_char().filter(|&c| keep(c)) {
            self.offset += c.len_utf8();
            self.column += 1;
        }
    }

    fn digit_at(&self, byte: usize) -> bool {
        self.text
            .as_bytes()
            .get(byte)
            .is_some_and(u8::is_ascii_digit)
    }

    /// The next token, or `None` at the end of the formula.
    pub(super) fn next_token(&mut self) -> Result<Option<Token<'a>>, FormulaError> {
        self.take_while(char::is_whitespace);
        let Some(c) = self.peek_char() else {
            return Ok(None);
        };
        let (start, column) = (self.offset, self.column);
        let kind = if c.is_ascii_digit() || (c == '.' && self.digit_at(start + 1)) {
            self.number(start, column)?
        } else if c.is_alphabetic() || c == '_' {
            self.take_while(|c| c.is_alphanumeric() || c == '_');
            TokenKind::Name(&self.text[start..self.offset])
        } else {
            self.offset += c.len_utf8();
            self.column += 1;
            match c {
                '(' => TokenKind::Open,
                ')' => TokenKind::Close,
                '+' => TokenKind::Operator(BinaryOp::Add),
                // Typographic minus signs, as copied from typeset papers.
                '-' | '\u{2212}' | '\u{2013}' => TokenKind::Operator(BinaryOp::Subtract),
                '*' | '\u{d7}' | '\u{b7}' | '\u{22c5}' => TokenKind::Operator(BinaryOp::Multiply),
                '/' => TokenKind::Operator(BinaryOp::Divide),
                '^' => TokenKind::Operator(BinaryOp::Power),
                _ => {
                    return Err(FormulaError::syntax(
                        column,
                        format!(
                            "unexpected character '{}' at column {column}",
                            c.escape_debug()
                        ),
                    ));
                }
            }
        };
        Ok(Some(Token {
            kind,
            text: &self.text[start..self.offset],
            column,
        }))
    }

    /// Digits, an optional fraction and an optional exponent: `2`, `0.3`, `.5`, `1e-3`.
    fn number(&mut self, start: usize, column: usize) -> Result<TokenKind<'a>, FormulaError> {
        let is_digit = |c: char| c.is_ascii_digit();
        self.take_while(is_digit);
        if self.peek_char() == Some('.') {
            self.offset += 1;
            self.column += 1;
            self.take_while(is_digit);
        }
        if matches!(self.peek_char(), Some('e' | 'E')) {
            let bytes = self.text.as_bytes();
            let sign = usize::from(matches!(bytes.get(self.offset + 1), Some(b'+' | b'-')));
            if self.digit_at(self.offset + 1 + sign) {
                self.offset += 1 + sign;
                self.column += 1 + sign;
                self.take_while(is_digit);
            }
        }
        let literal = &self.text[start..self.offset];
        let value: f64 = literal.parse().map_err(|_| {
            FormulaError::syntax(
                column,
                format!("malformed number '{}' at column {column}", shown(literal)),
            )
        })?;
        if !value.is_finite() {
            return Err(FormulaError::syntax(
                column,
                format!(
                    "number '{}' at column {column} is out of range",
                    shown(literal)
                ),
            ));
        }
        Ok(TokenKind::Number(value))
    }
}
