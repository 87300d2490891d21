//! `vdc inspect ROBOT.urdf [--format text|json|dot] [--q NAME=VALUE ...]`: the virtual decomposition of a
//! robot — objects, joints in internal order, cuts (driving → driven), arms — and every U-matrix at a
//! configuration (all joints at 0 unless `--q` says otherwise).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

use clap::{Args, ValueEnum};
use vdc_graph::decomposition::{fmt_num, format_matrix};
use vdc_graph::{Decomposition, Model};

use crate::cli::{find_joint, load_model};
use crate::error::CliError;

/// Arguments of `vdc inspect`.
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// The robot's URDF file.
    pub robot: PathBuf,
    /// Output format: a readable listing, JSON, or a Graphviz DOT graph.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Joint coordinates for the U-matrices, as NAME=VALUE (rad or m); repeat the option
    /// (`--q a=0.1 --q b=0.2`) or separate with commas (`--q a=0.1,b=0.2`). Joints not named are at 0.
    #[arg(long = "q", value_name = "NAME=VALUE", value_delimiter = ',')]
    pub q: Vec<String>,
}

/// Output formats of `vdc inspect`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// The decomposition as text, then every U-matrix as a 6×6 block.
    Text,
    /// Joints, objects, cuts, arms and U-matrices as one JSON document.
    Json,
    /// The decomposition graph in Graphviz DOT.
    Dot,
}

/// Runs `vdc inspect`.
pub fn run(args: &InspectArgs) -> Result<(), CliError> {
    let model = load_model(&args.robot)?;
    let q = parse_configuration(&model, &args.q)?;
    let decomposition = Decomposition::new(&model);
    let out = match args.format {
        Format::Text => {
            let mut s = decomposition.to_text(&model);
            s.push_str(&u_matrix_listing(&model, &decomposition, &q));
            s
        }
        Format::Json => {
            let json = decomposition.to_json(&model, &q);
            let mut s = serde_json::to_string_pretty(&json).map_err(|e| {
                CliError::Write(std::io::Error::new(std::io::ErrorKind::InvalidData, e))
            })?;
            s.push('\n');
            s
        }
        Format::Dot => decomposition.to_dot(&model),
    };
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    lock.write_all(out.as_bytes())
        .and_then(|()| lock.flush())
        .map_err(CliError::Write)
}

/// Joint coordinates in model order from `NAME=VALUE` items; joints not named are 0.
pub fn parse_configuration(model: &Model, items: &[String]) -> Result<Vec<f64>, CliError> {
    let mut q = vec![0.0; model.dof()];
    let mut given = vec![false; model.dof()];
    for item in items {
        let bad = |message: &str| CliError::BadOption {
            option: "--q",
            value: item.clone(),
            message: message.to_string(),
        };
        let Some((name, value)) = item.split_once('=') else {
            return Err(bad("expected NAME=VALUE"));
        };
        let (name, value) = (name.trim(), value.trim());
        let j = find_joint(model, name, |hint| CliError::UnknownJointOption {
            option: "--q",
            value: item.clone(),
            robot: model.name().to_string(),
            joint: name.to_string(),
            hint,
        })?;
        let x: f64 = value
            .parse()
            .map_err(|_| bad(&format!("'{value}' is not a number")))?;
        if !x.is_finite() {
            return Err(bad(&format!("'{value}' is not a finite number")));
        }
        if given[j] {
            return Err(bad(&format!("joint '{name}' is given more than once")));
        }
        given[j] = true;
        q[j] = x;
    }
    Ok(q)
}

/// Every U-matrix of the decomposition at `q`, each as its name and a 6×6 block.
pub fn u_matrix_listing(model: &Model, decomposition: &Decomposition, q: &[f64]) -> String {
    let mut s = String::new();
    let moved: Vec<String> = model
        .joint_names()
        .zip(q)
        .filter(|(_, x)| **x != 0.0)
        .map(|(n, x)| format!("{n} = {}", fmt_num(*x)))
        .collect();
    let configuration = if moved.is_empty() {
        "every joint at 0".to_string()
    } else {
        format!("{}; every other joint at 0", moved.join(", "))
    };
    let _ = writeln!(
        s,
        "U-matrices ({configuration}); ^A U_B maps a force [f; m] at B to A, its transpose a velocity [v; ω] at A to B:"
    );
    for nt in decomposition.u_matrices(model, q) {
        let _ = writeln!(s, "  {}", nt.u_matrix_title());
        s.push_str(&format_matrix(&nt.transform.u_matrix(), "    "));
    }
    s
}
