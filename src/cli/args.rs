//! A tiny argument reader: `--flag value` pairs and positional arguments.

use std::fmt;

/// A CLI failure: one line naming the problem (and, for files, the path and line).
#[derive(Debug)]
pub struct CliError(String);

impl CliError {
    /// Wraps a message.
    pub fn new(msg: impl Into<String>) -> Self {
        Self(msg.into())
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// Parsed command-line arguments of one subcommand.
pub struct Args {
    flags: Vec<(String, Option<String>)>,
    positional: Vec<String>,
}

impl Args {
    /// Splits `raw` into `--name value` flags (a flag followed by another flag or nothing
    /// has no value) and positional arguments.
    pub fn new(raw: &[String]) -> Self {
        let mut flags = Vec::new();
        let mut positional = Vec::new();
        let mut i = 0;
        while i < raw.len() {
            let a = &raw[i];
            if let Some(name) = a.strip_prefix("--") {
                if let Some((k, v)) = name.split_once('=') {
                    flags.push((k.to_string(), Some(v.to_string())));
                } else if i + 1 < raw.len() && !raw[i + 1].starts_with("--") {
                    flags.push((name.to_string(), Some(raw[i + 1].clone())));
                    i += 1;
                } else {
                    flags.push((name.to_string(), None));
                }
            } else {
                positional.push(a.clone());
            }
            i += 1;
        }
        Self { flags, positional }
    }

    /// The value of `--name`, if given.
    pub fn opt(&self, name: &str) -> Option<&str> {
        self.flags
            .iter()
            .find(|(k, _)| k == name)
            .and_then(|(_, v)| v.as_deref())
    }

    /// The value of `--name`, or an error saying it is required.
    pub fn req(&self, name: &str) -> Result<&str, CliError> {
        self.opt(name)
            .ok_or_else(|| CliError::new(format!("missing required option --{name}")))
    }

    /// The value of `--name` parsed as `T`, or `default` when absent.
    pub fn parse_or<T: std::str::FromStr>(&self, name: &str, default: T) -> Result<T, CliError> {
        match self.opt(name) {
            None => Ok(default),
            Some(v) => v
                .parse()
                .map_err(|_| CliError::new(format!("--{name}: cannot parse `{v}`"))),
        }
    }

    /// Positional arguments in order.
    pub fn positional(&self) -> &[String] {
        &self.positional
    }

    /// Errors on any flag not in `known`, so typos are not silently ignored.
    pub fn check_known(&self, known: &[&str]) -> Result<(), CliError> {
        for (k, _) in &self.flags {
            if !known.contains(&k.as_str()) {
                return Err(CliError::new(format!("unknown option --{k}")));
            }
        }
        Ok(())
    }
}
