//! The `ebullition` binary: parse the command line and hand it to the library.

use clap::Parser;

fn main() {
    let cli = ebullition::Cli::parse();
    std::process::exit(ebullition::run(cli));
}
