//! Large generated robots, to measure how set-up and run time grow with the robot: a serial chain of `N`
//! revolute joints, or a torso carrying `A` arms of `J` joints, written as `robot.urdf` with a
//! `scenario.toml` that runs it (zero gravity, default gains, the first joint on a slow sine).
//!
//! ```sh
//! cargo run --release --example large_robot -- chain 20000 target/chain_20000 0.1
//! cargo run --release --example large_robot -- tree 500 10 target/tree_500x10 1.0
//! cargo run --release -- simulate target/chain_20000/scenario.toml --out target/chain_20000/out --no-plots
//! ```
//!
//! Without arguments it writes a 100-link chain for 0.1 s into `target/large_robot`.

#[path = "../benches/common/mod.rs"]
mod common;

use std::path::PathBuf;

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |k: usize| -> Result<usize, Box<dyn std::error::Error>> {
        let text = args
            .get(k)
            .ok_or("missing a size: chain N DIR [S] or tree A J DIR [S]")?;
        Ok(text
            .parse()
            .map_err(|_| format!("'{text}' is not a size"))?)
    };
    let (urdf, moving, rest) = match args.first().map(String::as_str) {
        None => (common::chain_urdf(100), "j1".to_string(), 3),
        Some("chain") => (common::chain_urdf(number(1)?), "j1".to_string(), 2),
        Some("tree") => (
            common::tree_urdf(number(1)?, number(2)?),
            "a0_j1".to_string(),
            3,
        ),
        Some(other) => return Err(format!("'{other}': expected chain or tree").into()),
    };
    let dir = args
        .get(rest)
        .map(PathBuf::from)
        .unwrap_or_else(|| common::root().join("target/large_robot"));
    let duration: f64 = match args.get(rest + 1) {
        Some(text) => text
            .parse()
            .map_err(|_| format!("'{text}' is not a duration in seconds"))?,
        None => 0.1,
    };
    std::fs::create_dir_all(&dir)?;
    let robot = dir.join("robot.urdf");
    std::fs::write(&robot, urdf)?;
    let robot = robot.canonicalize()?;
    std::fs::write(
        dir.join("scenario.toml"),
        common::scenario_toml(&robot, duration, &moving),
    )?;
    println!("{}", dir.join("scenario.toml").display());
    Ok(())
}
