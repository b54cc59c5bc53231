//! TODO(owner): see docs/DESIGN.md
use super::CliResult;

#[derive(clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> CliResult {
    Err("not implemented yet".into())
}
