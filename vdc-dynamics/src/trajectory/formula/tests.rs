//! The jets against hand-derived derivatives and central finite differences, and the formulas that
//! used to defeat symbolic differentiation: long flat sums, Fourier series, long products, a
//! megabyte of text, control characters.

use super::jet::Jet;
use super::*;

fn jet_of(text: &str, t: f64) -> Jet {
    compile(text)
        .unwrap_or_else(|error| panic!("{text}: {error:?}"))
        .evaluate(t)
}

/// `|actual − expected| / max(1, |expected|)`.
fn relative_error(actual: f64, expected: f64) -> f64 {
    (actual - expected).abs() / expected.abs().max(1.0)
}

/// A function applied to the inner motion `u = offset + 0.3·t`, with its first and second
/// derivative written out independently of the jet rules.
struct Case {
    function: Function,
    offset: f64,
    value: fn(f64) -> f64,
    slope: fn(f64) -> f64,
    curvature: fn(f64) -> f64,
}

const INNER_RATE: f64 = 0.3;

fn cases() -> Vec<Case> {
    use std::f64::consts::{LN_2, LN_10};
    let case = |function, offset, value, slope, curvature| Case {
        function,
        offset,
        value,
        slope,
        curvature,
    };
    vec![
        case(Function::Sin, 0.2, f64::sin, f64::cos, |u| -u.sin()),
        case(Function::Cos, 0.2, f64::cos, |u| -u.sin(), |u| -u.cos()),
        case(
            Function::Tan,
            0.1,
            f64::tan,
            |u| 1.0 / u.cos().powi(2),
            |u| 2.0 * u.sin() / u.cos().powi(3),
        ),
        case(
            Function::Asin,
            0.1,
            f64::asin,
            |u| (1.0 - u * u).powf(-0.5),
            |u| u * (1.0 - u * u).powf(-1.5),
        ),
        case(
            Function::Acos,
            0.1,
            f64::acos,
            |u| -(1.0 - u * u).powf(-0.5),
            |u| -u * (1.0 - u * u).powf(-1.5),
        ),
        case(
            Function::Atan,
            0.2,
            f64::atan,
            |u| 1.0 / (1.0 + u * u),
            |u| -2.0 * u / (1.0 + u * u).powi(2),
        ),
        case(Function::Sinh, 0.2, f64::sinh, f64::cosh, f64::sinh),
        case(Function::Cosh, 0.2, f64::cosh, f64::sinh, f64::cosh),
        case(
            Function::Tanh,
            0.2,
            f64::tanh,
            |u| 1.0 / u.cosh().powi(2),
            |u| -2.0 * u.sinh() / u.cosh().powi(3),
        ),
        case(
            Function::Asinh,
            0.2,
            f64::asinh,
            |u| (1.0 + u * u).powf(-0.5),
            |u| -u * (1.0 + u * u).powf(-1.5),
        ),
        case(
            Function::Acosh,
            1.5,
            f64::acosh,
            |u| (u * u - 1.0).powf(-0.5),
            |u| -u * (u * u - 1.0).powf(-1.5),
        ),
        case(
            Function::Atanh,
            0.1,
            f64::atanh,
            |u| 1.0 / (1.0 - u * u),
            |u| 2.0 * u / (1.0 - u * u).powi(2),
        ),
        case(Function::Exp, 0.2, f64::exp, f64::exp, f64::exp),
        case(Function::Ln, 0.5, f64::ln, |u| 1.0 / u, |u| -1.0 / (u * u)),
        case(Function::Log, 0.5, f64::ln, |u| 1.0 / u, |u| -1.0 / (u * u)),
        case(
            Function::Log2,
            0.5,
            f64::log2,
            |u| 1.0 / (u * LN_2),
            |u| -1.0 / (u * u * LN_2),
        ),
        case(
            Function::Log10,
            0.5,
            f64::log10,
            |u| 1.0 / (u * LN_10),
            |u| -1.0 / (u * u * LN_10),
        ),
        case(
            Function::Sqrt,
            0.5,
            f64::sqrt,
            |u| 0.5 / u.sqrt(),
            |u| -0.25 * u.powf(-1.5),
        ),
    ]
}

const TIMES: [f64; 4] = [0.0, 0.2, 0.5, 0.9];

#[test]
fn every_function_matches_its_hand_derived_derivatives() {
    let cases = cases();
    assert_eq!(cases.len(), Function::ALL.len(), "one case per function");
    let mut worst = 0.0_f64;
    for case in &cases {
        let text = format!("{}({} + {INNER_RATE}*t)", case.function.name(), case.offset);
        for t in TIMES {
            let u = case.offset + INNER_RATE * t;
            let jet = jet_of(&text, t);
            let errors = [
                relative_error(jet.value, (case.value)(u)),
                relative_error(jet.first, (case.slope)(u) * INNER_RATE),
                relative_error(jet.second, (case.curvature)(u) * INNER_RATE * INNER_RATE),
            ];
            for error in errors {
                worst = worst.max(error);
                // Measured worst: 1.1e-16 (rounding of the last bit).
                assert!(error <= 4e-16, "{text} at t = {t}: {jet:?}, error {error}");
            }
        }
    }
    println!("largest relative error against the hand-derived derivatives: {worst:e}");
}

/// `(f(t + h) − f(t − h)) / 2h` and `(f(t + h) − 2f(t) + f(t − h)) / h²`.
fn central_differences(text: &str, t: f64, h: f64) -> (f64, f64) {
    let at = |t| jet_of(text, t).value;
    let (before, here, after) = (at(t - h), at(t), at(t + h));
    (
        (after - before) / (2.0 * h),
        (after - 2.0 * here + before) / (h * h),
    )
}

#[test]
fn every_function_and_operator_matches_central_differences() {
    let mut texts: Vec<String> = cases()
        .iter()
        .map(|case| format!("{}({} + {INNER_RATE}*t)", case.function.name(), case.offset))
        .collect();
    texts.extend(
        [
            "t^2 - 3*t^3/(1 + t^2)",
            "(1.5 + t)^sin(t)",
            "2^(t^2)",
            "(0.5 + t)^2.5",
            "(0.5 + t)^(0.5 + t)",
            "-exp(-t)*cos(3*t)",
            "1/(2 + sin(t))",
        ]
        .map(str::to_owned),
    );
    let h = 1e-4;
    let (mut worst_first, mut worst_second) = (0.0_f64, 0.0_f64);
    for text in &texts {
        for t in [0.2, 0.5, 0.9] {
            let jet = jet_of(text, t);
            let (first, second) = central_differences(text, t, h);
            let (first_error, second_error) = (
                relative_error(jet.first, first),
                relative_error(jet.second, second),
            );
            worst_first = worst_first.max(first_error);
            worst_second = worst_second.max(second_error);
            // Measured worst: 2.1e-8 (h²/6·q⃛ truncation) and 4.7e-8 (h²/12·q⁗ and rounding).
            assert!(first_error <= 6e-8, "{text} at {t}: {jet:?} vs {first}");
            assert!(second_error <= 1.5e-7, "{text} at {t}: {jet:?} vs {second}");
        }
    }
    println!(
        "largest relative differences: velocity {worst_first:e}, acceleration {worst_second:e}"
    );
}

#[test]
fn powers_follow_the_power_rule_for_negative_bases_and_at_zero() {
    // t² at a negative time: a^b with a < 0 has no logarithm, the power rule needs none.
    let jet = jet_of("t^2", -0.7);
    assert_eq!((jet.value, jet.first, jet.second), (-0.7 * -0.7, -1.4, 2.0));
    let jet = jet_of("t^3", 0.0);
    assert_eq!((jet.value, jet.first, jet.second), (0.0, 0.0, 0.0));
    // √t at 0: the position is finite, the velocity is not.
    for text in ["sqrt(t)", "t^0.5"] {
        let jet = jet_of(text, 0.0);
        assert_eq!(jet.value, 0.0, "{text}");
        assert_eq!(jet.first, f64::INFINITY, "{text}");
    }
    // A formula without t has exactly zero derivatives, even where its slope would be infinite.
    let jet = jet_of("sqrt(0) + 2^3^2", 1.0);
    assert_eq!((jet.value, jet.first, jet.second), (512.0, 0.0, 0.0));
}

#[test]
fn a_flat_sum_of_257_terms_is_accepted() {
    let text = vec!["t"; 257].join("+");
    let jet = jet_of(&text, 0.5);
    assert_eq!((jet.value, jet.first, jet.second), (128.5, 257.0, 0.0));
    let text = vec!["t"; 257].join("*");
    let jet = jet_of(&text, 1.0);
    assert_eq!(
        (jet.value, jet.first, jet.second),
        (1.0, 257.0, 257.0 * 256.0)
    );
}

#[test]
fn a_fourier_sum_of_300_terms_is_accepted() {
    // q = Σ (1/k)·sin(0.1k·t + 0.01k), q̇ = Σ 0.1·cos(…), q̈ = −Σ 0.01k·sin(…).
    let text = (1..=300)
        .map(|k| format!("1/{k}*sin({}*t + {})", 0.1 * k as f64, 0.01 * k as f64))
        .collect::<Vec<_>>()
        .join(" + ");
    let mut worst = 0.0_f64;
    for t in [0.0, 0.37, 2.0] {
        let jet = jet_of(&text, t);
        let (mut value, mut first, mut second) = (0.0, 0.0, 0.0);
        for k in 1..=300 {
            let k = k as f64;
            let phase = 0.1 * k * t + 0.01 * k;
            value += phase.sin() / k;
            first += 0.1 * phase.cos();
            second -= 0.01 * k * phase.sin();
        }
        // Measured worst: 5.2e-15 relative (summation order).
        for (got, want) in [(jet.value, value), (jet.first, first), (jet.second, second)] {
            worst = worst.max(relative_error(got, want));
            assert!(
                relative_error(got, want) <= 1.6e-14,
                "at {t}: {got} vs {want}"
            );
        }
    }
    println!("300-term Fourier sum: largest relative error {worst:e}");
}

/// The 250-cosine product of a 21 KB scenario (one joint of six), which symbolic differentiation
/// amplified into hundreds of megabytes.
fn product_of_cosines(count: usize) -> (String, Vec<f64>) {
    let rates: Vec<f64> = (1..=count).map(|k| 0.001 * k as f64).collect();
    let factors: Vec<String> = rates.iter().map(|c| format!("cos({c}*t)")).collect();
    (format!("0.1*{}", factors.join("*")), rates)
}

#[test]
fn a_product_of_250_cosines_compiles_linearly_and_differentiates_exactly() {
    let (text, rates) = product_of_cosines(250);
    let program = compile(&text).unwrap();
    // Per factor: t, rate·, cos, and × joining it to the product (the first factor joined to the leading
    // constant as 0.1·): linear, nothing amplified.
    assert_eq!(program.len(), 4 * 250);
    let mut worst = 0.0_f64;
    for t in [0.0, 0.8, 3.0] {
        // q = 0.1·Π cos(cₖt): q̇ = q·s with s = −Σ cₖ·tan(cₖt), q̈ = q·(s² − Σ cₖ²/cos²(cₖt)).
        let value = 0.1 * rates.iter().map(|c| (c * t).cos()).product::<f64>();
        let slope: f64 = rates.iter().map(|c| -c * (c * t).tan()).sum();
        let bend: f64 = rates.iter().map(|c| c * c / (c * t).cos().powi(2)).sum();
        let jet = program.evaluate(t);
        let errors = [
            relative_error(jet.value, value),
            relative_error(jet.first, value * slope),
            relative_error(jet.second, value * (slope * slope - bend)),
        ];
        for error in errors {
            worst = worst.max(error);
            // Measured worst: 1.4e-16 relative.
            assert!(error <= 4e-16, "at {t}: {jet:?}, error {error}");
        }
    }
    println!("250-cosine product: largest relative error {worst:e}");
}

#[test]
fn a_megabyte_formula_compiles_and_its_errors_quote_80_characters() {
    let term = "0.5*t + ";
    let body = term.repeat(1_000_000 / term.len());
    let text = format!("{body}t");
    assert!(text.len() >= 1_000_000);
    let jet = jet_of(&text, 2.0);
    let terms = (1_000_000 / term.len()) as f64;
    assert_eq!(jet.first, 0.5 * terms + 1.0);

    let broken = format!("{body}x");
    let error = compile(&broken).unwrap_err().for_expression(&broken);
    let message = error.to_string();
    let TrajectoryError::UnknownVariable {
        expression, column, ..
    } = error
    else {
        panic!("{message}");
    };
    assert_eq!(column, broken.chars().count());
    assert!(expression.chars().count() <= EXCERPT_CHARS, "{expression}");
    assert!(expression.starts_with('…') && expression.ends_with("0.5*t + x"));
    assert!(message.chars().count() < 200, "{message}");
}

#[test]
fn control_characters_are_never_echoed() {
    for text in [
        "t + \u{1b}",
        "\u{1b}[31mt",
        "sin(\u{1b})",
        "x\u{1b}",
        "t \u{7}+ 1",
    ] {
        let error = compile(text).unwrap_err().for_expression(text);
        let message = error.to_string();
        assert!(!message.chars().any(char::is_control), "{message:?}");
        assert!(message.contains("\\u{"), "{message}");
    }
    let text = "t + \u{1b}";
    assert_eq!(
        compile(text).unwrap_err().for_expression(text).to_string(),
        r#"syntax error in expression "t + \u{1b}": unexpected character '\u{1b}' at column 5"#
    );
}

#[test]
fn excerpts_keep_short_texts_and_cut_long_ones_around_the_fault() {
    assert_eq!(excerpt("sin(t", 4), "sin(t");
    let long: String = (0..200)
        .map(|i| char::from(b'a' + (i % 26) as u8))
        .collect();
    let start = excerpt(&long, 1);
    assert_eq!(start.chars().count(), EXCERPT_CHARS - 1);
    assert!(start.starts_with("abc") && start.ends_with('…'));
    let middle = excerpt(&long, 100);
    assert_eq!(middle.chars().count(), EXCERPT_CHARS);
    // Character 100 of the text (1-based) sits a third of the way into the window.
    let fault = long.chars().nth(99).unwrap();
    assert_eq!(middle.chars().nth(1 + 26), Some(fault));
    let end = excerpt(&long, 200);
    assert!(end.starts_with('…') && end.ends_with(&long[190..]));
    // Multi-byte characters are cut at character boundaries.
    let greek = "π".repeat(200);
    assert_eq!(excerpt(&greek, 100).chars().count(), EXCERPT_CHARS);
    assert_eq!(shown(&"x".repeat(100)).chars().count(), 33);
}

#[test]
fn deep_formulas_run_on_the_large_stack() {
    // A formula past the small stack runs on the large one; both are arrays on the call stack.
    let text = format!("{}t{}", "(t + ".repeat(100), ")".repeat(100));
    let jet = jet_of(&text, 1.0);
    assert_eq!((jet.value, jet.first, jet.second), (101.0, 101.0, 0.0));
}

/// A binary operation with one constant operand runs as one instruction carrying the constant; its jet
/// rule is the general one with the constant's zero derivatives, to the last bit (`==` also equates the
/// two zeros, whose sign a product may change).
#[test]
fn operations_with_a_constant_give_the_general_rule_s_numbers() {
    let operands = [
        Jet {
            value: 0.7,
            first: -1.3,
            second: 2.9,
        },
        Jet {
            value: -2.5,
            first: 0.4,
            second: -0.05,
        },
        Jet {
            value: 1.0e-3,
            first: 0.0,
            second: 7.0,
        },
    ];
    let ops = [
        BinaryOp::Add,
        BinaryOp::Subtract,
        BinaryOp::Multiply,
        BinaryOp::Divide,
        BinaryOp::Power,
    ];
    let mut compared = 0;
    for a in operands {
        for c in [3.0, -0.25, 2.0, 0.5] {
            for op in ops {
                let same = |special: Jet, general: Jet, what: &str| {
                    for (x, y) in [
                        (special.value, general.value),
                        (special.first, general.first),
                        (special.second, general.second),
                    ] {
                        assert!(
                            x == y || (x.is_nan() && y.is_nan()),
                            "{what}: {special:?} vs {general:?}"
                        );
                    }
                };
                same(
                    a.with_right_constant(op, c),
                    Jet::binary(op, a, Jet::constant(c)),
                    &format!("{a:?} {op:?} {c}"),
                );
                same(
                    a.with_left_constant(c, op),
                    Jet::binary(op, Jet::constant(c), a),
                    &format!("{c} {op:?} {a:?}"),
                );
                compared += 2;
            }
        }
    }
    assert_eq!(compared, 3 * 4 * 5 * 2);
}

/// The constant operands are taken into the instructions wherever they stand: the bench formula
/// `m + 0.2 * sin(w * t + p)` is six instructions, and each constant's side is kept (`2 - t` is not
/// `t - 2`, `2 / t` not `t / 2`).
#[test]
fn constant_operands_are_carried_by_the_instructions() {
    assert_eq!(compile("0.3 + 0.2 * sin(0.5 * t + 0.1)").unwrap().len(), 6);
    for (text, expected, instructions) in [
        ("2 - t", 2.0 - 1.5, 2),
        ("t - 2", 1.5 - 2.0, 2),
        ("2 / t", 2.0 / 1.5, 2),
        ("t / 2", 1.5 / 2.0, 2),
        ("2 ^ t", 2.0_f64.powf(1.5), 2),
        ("t ^ 2", 2.25, 2),
        ("3 * (2 - t)", 3.0 * (2.0 - 1.5), 3),
        ("(t - 1) / (2 * 4)", (1.5 - 1.0) / 8.0, 3),
    ] {
        let program = compile(text).unwrap();
        assert_eq!(program.len(), instructions, "{text}");
        assert_eq!(program.evaluate(1.5).value, expected, "{text}");
    }
}
