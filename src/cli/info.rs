//! `cactus info` (being written).

use super::{Args, CliError};

pub fn run(_args: Args) -> Result<(), CliError> {
    Err(CliError::new("not implemented yet"))
}
