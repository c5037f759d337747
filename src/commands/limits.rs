//! `--max-memory SIZE` and `--max-disk SIZE` of `sweep`, `simulate` and
//! `merge`: the memory and disk the resource estimate takes in place of what
//! this machine reports (`MemAvailable`, the output directory's free space),
//! handed to the job as [`Limits`] (the library reads no environment). Above
//! the machine's figure a run goes ahead at its user's risk, with a notice;
//! below it, it is refused sooner.

use std::path::Path;

use clap::Args;

use gearsweep::job::machine::{Limits, ThisMachine};
use gearsweep::sweep::resources::{gigabytes, Machine};

use crate::commands::out::errln;

/// The limits a user states in place of the machine's figures.
#[derive(Args, Debug, Clone, Copy, Default)]
pub struct LimitFlags {
    /// Memory the run may take, in place of what the machine reports as
    /// available (MemAvailable): a size such as 500M, 2G or 1T (K, M, G, T:
    /// powers of 1000; Ki, Mi, Gi, Ti: of 1024). Above it at your own risk.
    #[arg(long, value_name = "SIZE", value_parser = parse_size)]
    pub max_memory: Option<u64>,
    /// Disk space the record may take, in place of the free space of its
    /// directory: a size such as 500M, 2G or 1T. Above it at your own risk.
    #[arg(long, value_name = "SIZE", value_parser = parse_size)]
    pub max_disk: Option<u64>,
}

impl LimitFlags {
    /// The limits for the job, after a notice for each one above what this
    /// machine reports (`out`: the record, whose directory's space is meant).
    pub fn limits(&self, out: Option<&Path>) -> Limits {
        let machine = ThisMachine;
        if let (Some(stated), Some(available)) = (self.max_memory, machine.available_memory_bytes())
        {
            if stated > available {
                errln!(
                    "note: --max-memory {} is above the {} this machine has available: the estimate takes it, at your own risk (the run may swap or be killed for memory)",
                    gigabytes(stated),
                    gigabytes(available)
                );
            }
        }
        if let (Some(stated), Some(out)) = (self.max_disk, out) {
            let dir = match out.parent() {
                Some(p) if !p.as_os_str().is_empty() => p,
                _ => Path::new("."),
            };
            if let Some(free) = machine.free_disk_bytes(dir) {
                if stated > free {
                    errln!(
                        "note: --max-disk {} is above the {} free in {}: the estimate takes it, at your own risk (the record may fill the disk; its complete chunks are kept for --resume)",
                        gigabytes(stated),
                        gigabytes(free),
                        dir.display()
                    );
                }
            }
        }
        Limits {
            memory_bytes: self.max_memory,
            disk_bytes: self.max_disk,
        }
    }
}

/// A size as typed: a whole or decimal number with an optional unit (K, M,
/// G, T: powers of 1000; Ki, Mi, Gi, Ti: of 1024; an optional trailing B),
/// at least one byte and at most 2^64 − 1.
pub fn parse_size(text: &str) -> Result<u64, String> {
    const ALLOWED: &str =
        "a size of at least 1 byte, such as 500M, 2G or 1T (K, M, G, T: powers of 1000; Ki, Mi, Gi, Ti: of 1024; an optional B)";
    let bad = || format!("expected {ALLOWED}");
    let trimmed = text.trim();
    let unit_at = trimmed
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(trimmed.len());
    let (number, unit) = trimmed.split_at(unit_at);
    let unit = unit.trim().to_ascii_uppercase();
    let scale: f64 = match unit.strip_suffix('B').unwrap_or(&unit) {
        "" => 1.0,
        "K" => 1e3,
        "M" => 1e6,
        "G" => 1e9,
        "T" => 1e12,
        "KI" => 1024.0,
        "MI" => 1024f64.powi(2),
        "GI" => 1024f64.powi(3),
        "TI" => 1024f64.powi(4),
        _ => return Err(bad()),
    };
    let value: f64 = number.parse().map_err(|_| bad())?;
    let bytes = (value * scale).round();
    if !bytes.is_finite() || bytes < 1.0 || bytes >= u64::MAX as f64 {
        return Err(bad());
    }
    Ok(bytes as u64)
}

#[cfg(test)]
mod tests {
    use super::parse_size;

    #[test]
    fn sizes_read_with_their_units_and_bad_ones_are_refused() {
        assert_eq!(parse_size("500M"), Ok(500_000_000));
        assert_eq!(parse_size("2G"), Ok(2_000_000_000));
        assert_eq!(parse_size("1T"), Ok(1_000_000_000_000));
        assert_eq!(parse_size("1.5GB"), Ok(1_500_000_000));
        assert_eq!(parse_size("4Ki"), Ok(4096));
        assert_eq!(parse_size("2GiB"), Ok(2 << 30));
        assert_eq!(parse_size("123"), Ok(123));
        assert_eq!(parse_size("10B"), Ok(10));
        for bad in [
            "",
            "M",
            "B",
            "-1G",
            "0",
            "1X",
            "1.2.3G",
            "1e3",
            "99999999999T",
            "nan",
        ] {
            assert!(parse_size(bad).is_err(), "{bad:?} was read");
        }
    }
}
