//! `dustmd` command line: parse, call the library.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
