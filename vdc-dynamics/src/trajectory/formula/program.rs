//! A formula compiled to postfix instructions, evaluated on second-order jets over a fixed-size
//! stack: `q`, `q̇` and `q̈` in one pass, with no heap allocation.

use super::jet::Jet;
use super::{BinaryOp, Function, NESTING_LIMIT};

/// One postfix instruction.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Instruction {
    /// Pushes a number.
    Constant(f64),
    /// Pushes the jet of `t`.
    Time,
    /// Negates the top of the stack.
    Negate,
    /// Applies a function to the top of the stack.
    Call(Function),
    /// Pops the right operand, then the left one, pushes the result.
    Binary(BinaryOp),
}

/// Stack of the common case: every formula whose evaluation needs at most this many slots runs on
/// a small stack.
const SMALL_STACK: usize = 16;
/// Stack of the deepest formula accepted: each of [`NESTING_LIMIT`] waiting binary operations holds
/// its left operand, plus the operand being computed.
const LARGE_STACK: usize = NESTING_LIMIT + 1;

/// A compiled formula.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Program {
    instructions: Box<[Instruction]>,
    /// Most stack slots evaluation needs.
    stack_need: usize,
}

impl Program {
    /// Value, first and second time derivative of the formula at `t`.
    pub(crate) fn evaluate(&self, t: f64) -> Jet {
        if self.stack_need <= SMALL_STACK {
            self.run::<SMALL_STACK>(t)
        } else {
            self.run::<LARGE_STACK>(t)
        }
    }

    fn run<const SLOTS: usize>(&self, t: f64) -> Jet {
        let mut stack = [Jet::default(); SLOTS];
        let mut len = 0;
        for instruction in &self.instructions {
            match *instruction {
                Instruction::Constant(value) => {
                    stack[len] = Jet::constant(value);
                    len += 1;
                }
                Instruction::Time => {
                    stack[len] = Jet::time(t);
                    len += 1;
                }
                Instruction::Negate => stack[len - 1] = stack[len - 1].negate(),
                Instruction::Call(function) => stack[len - 1] = stack[len - 1].call(function),
                Instruction::Binary(op) => {
                    len -= 1;
                    stack[len - 1] = Jet::binary(op, stack[len - 1], stack[len]);
                }
            }
        }
        stack[0]
    }

    /// Whether evaluation fits the largest stack. The nesting limit guarantees it; this is checked
    /// once more so that evaluation can never index past the stack.
    pub(super) fn fits_stack(&self) -> bool {
        self.stack_need <= LARGE_STACK
    }

    /// Number of instructions (for tests of the compiled size).
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.instructions.len()
    }
}

/// Writes a program in postfix order, folding operations on constants as it goes.
///
/// Folding computes with the same jet operations evaluation would use, so a folded program gives
/// the same numbers as the unfolded one; a formula without `t` becomes a single constant whose
/// derivatives are exactly zero.
#[derive(Debug, Default)]
pub(super) struct ProgramBuilder {
    instructions: Vec<Instruction>,
    /// Values on the evaluation stack after the instructions so far.
    stack_len: usize,
    stack_need: usize,
}

impl ProgramBuilder {
    fn push_value(&mut self, instruction: Instruction) {
        self.instructions.push(instruction);
        self.stack_len += 1;
        self.stack_need = self.stack_need.max(self.stack_len);
    }

    pub(super) fn constant(&mut self, value: f64) {
        self.push_value(Instruction::Constant(value));
    }

    pub(super) fn time(&mut self) {
        self.push_value(Instruction::Time);
    }

    /// The constant on top of the stack, if the last instruction pushed one.
    fn top_constant(&self, from_end: usize) -> Option<f64> {
        let index = self.instructions.len().checked_sub(from_end + 1)?;
        match self.instructions[index] {
            Instruction::Constant(value) => Some(value),
            _ => None,
        }
    }

    fn replace_top_constant(&mut self, value: Jet) {
        let last = self.instructions.len() - 1;
        self.instructions[last] = Instruction::Constant(value.value);
    }

    pub(super) fn negate(&mut self) {
        match self.top_constant(0) {
            Some(value) => self.replace_top_constant(Jet::constant(value).negate()),
            None => self.instructions.push(Instruction::Negate),
        }
    }

    pub(super) fn call(&mut self, function: Function) {
        match self.top_constant(0) {
            Some(value) => self.replace_top_constant(Jet::constant(value).call(function)),
            None => self.instructions.push(Instruction::Call(function)),
        }
    }

    pub(super) fn binary(&mut self, op: BinaryOp) {
        self.stack_len -= 1;
        // Each constant instruction pushes exactly one value, so two constants at the end are the
        // two operands.
        if let (Some(right), Some(left)) = (self.top_constant(0), self.top_constant(1)) {
            self.instructions.pop();
            let folded = Jet::binary(op, Jet::constant(left), Jet::constant(right));
            self.replace_top_constant(folded);
        } else {
            self.instructions.push(Instruction::Binary(op));
        }
    }

    pub(super) fn finish(self) -> Program {
        debug_assert_eq!(self.stack_len, 1, "a finished program leaves one value");
        Program {
            instructions: self.instructions.into_boxed_slice(),
            stack_need: self.stack_need,
        }
    }
}
