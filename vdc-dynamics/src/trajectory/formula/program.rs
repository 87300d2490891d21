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
    /// The top of the stack `op` a number: a binary operation whose right operand is a constant.
    RightConstant(BinaryOp, f64),
    /// A number `op` the top of the stack: a binary operation whose left operand is a constant.
    LeftConstant(f64, BinaryOp),
}

/// Stack of the common case: every formula whose evaluation needs at most this many slots (the
/// bench's sinusoids and the paper's trajectories need two) runs on a stack this small, which costs
/// nothing to set up.
const TINY_STACK: usize = 4;
/// Stack of longer formulas.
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
        if self.stack_need <= TINY_STACK {
            self.run::<TINY_STACK>(t)
        } else if self.stack_need <= SMALL_STACK {
            self.run::<SMALL_STACK>(t)
        } else {
            self.run::<LARGE_STACK>(t)
        }
    }

    /// The program on a stack of `SLOTS` values whose top is kept apart, in `top`: an instruction
    /// that replaces the top (a call, a sign, an operation with a constant) never goes through
    /// memory, and a binary operation reads only its left operand from the stack.
    fn run<const SLOTS: usize>(&self, t: f64) -> Jet {
        let mut below = [Jet::default(); SLOTS];
        // Values under the top; the top itself is `top` once the first value is pushed.
        let mut len = 0;
        let mut top = Jet::default();
        for instruction in &self.instructions {
            let pushed = match *instruction {
                Instruction::Constant(value) => Jet::constant(value),
                Instruction::Time => Jet::time(t),
                Instruction::Negate => {
                    top = top.negate();
                    continue;
                }
                Instruction::Call(function) => {
                    top = top.call(function);
                    continue;
                }
                Instruction::RightConstant(op, value) => {
                    top = top.with_right_constant(op, value);
                    continue;
                }
                Instruction::LeftConstant(value, op) => {
                    top = top.with_left_constant(value, op);
                    continue;
                }
                Instruction::Binary(op) => {
                    len -= 1;
                    top = Jet::binary(op, below[len - 1], top);
                    continue;
                }
            };
            // A push: the old top goes under the new one.
            if len > 0 {
                below[len - 1] = top;
            }
            top = pushed;
            len += 1;
        }
        top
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
/// derivatives are exactly zero. A binary operation with one constant operand becomes one
/// instruction that carries the constant ([`Instruction::RightConstant`], [`Instruction::LeftConstant`]):
/// `0.2*sin(2*t)` runs as `t`, `2·`, `sin`, `0.2·` instead of six pushes and pops, and the jet rule
/// drops the products with the constant's zero derivatives.
#[derive(Debug, Default)]
pub(super) struct ProgramBuilder {
    instructions: Vec<Instruction>,
    /// Where the code of each value on the evaluation stack begins, bottom first.
    starts: Vec<usize>,
    /// Values on the evaluation stack after the instructions so far.
    stack_len: usize,
    stack_need: usize,
}

impl ProgramBuilder {
    fn push_value(&mut self, instruction: Instruction) {
        self.starts.push(self.instructions.len());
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
        let right_start = self
            .starts
            .pop()
            .expect("a binary operation has a right operand");
        let left_start = *self
            .starts
            .last()
            .expect("a binary operation has a left operand");
        // A value whose code is one constant instruction is that constant; each constant
        // instruction pushes exactly one value, so two constants at the end are the two operands.
        let left = match self.instructions[left_start] {
            Instruction::Constant(value) if right_start == left_start + 1 => Some(value),
            _ => None,
        };
        match (left, self.top_constant(0)) {
            (Some(left), Some(right)) => {
                self.instructions.pop();
                let folded = Jet::binary(op, Jet::constant(left), Jet::constant(right));
                self.replace_top_constant(folded);
            }
            (None, Some(right)) => {
                self.instructions.pop();
                self.instructions
                    .push(Instruction::RightConstant(op, right));
            }
            (Some(left), None) => {
                // The combined value's code now begins where the right operand's did, at the
                // index the constant leaves free.
                self.instructions.remove(left_start);
                self.instructions.push(Instruction::LeftConstant(left, op));
            }
            (None, None) => self.instructions.push(Instruction::Binary(op)),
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
