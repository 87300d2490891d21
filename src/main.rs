//! The `vdc` command-line tool; see [`vdc::cli`].

fn main() -> std::process::ExitCode {
    vdc::cli::main()
}
