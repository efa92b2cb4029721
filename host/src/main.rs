//! The `spherecast` command-line tool. With no subcommand it renders the
//! report's figures into `figures/`, with a contact sheet of all ten
//! (`figures/figures.png`), so `cargo run --release` shows them.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}
