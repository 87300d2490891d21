//! What the command-line tests share: the repository's root and the `vdc` binary run with an input.
#![allow(dead_code)] // each test file uses its own part of this module

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

/// The repository's root (where `Cargo.toml`, `robots/` and `tests/data/` are).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `vdc ARGS` with `stdin` as its standard input and collects its exit status and outputs.
pub fn vdc(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_vdc"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the vdc binary runs");
    let mut input = child.stdin.take().expect("stdin is piped");
    // Write from a thread: a large input and a large output must not wait on each other. A command that
    // fails before reading closes its input: the broken pipe is ignored.
    let text = stdin.to_string();
    let writer = std::thread::spawn(move || {
        let _ = input.write_all(text.as_bytes());
    });
    let out = child.wait_with_output().expect("vdc finishes");
    writer.join().unwrap();
    out
}

/// [`vdc`] that must succeed: its standard output.
pub fn vdc_ok(args: &[&str], stdin: &str) -> String {
    let out = vdc(args, stdin);
    assert_eq!(
        out.status.code(),
        Some(0),
        "vdc {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}
