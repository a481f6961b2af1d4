//! The memory budget of one render: every allocation whose size the input controls is
//! charged here *before* it is made.
//!
//! A Rust allocation failure aborts the process, so an over-large request cannot be caught
//! afterwards: the stage that is about to allocate asks [`Budget::charge`] first and turns a
//! refusal into [`Error::Budget`] (exit status 1 with one `error:` line). The budget counts
//! the memory the input makes us hold — expanded XML text, the tree, style rules, the scene's
//! paths and items, and the transient work of a stage (dashes, layers, segments) — not the
//! program's fixed overhead. Estimates are per kind of allocation and documented where they
//! are charged; they are upper bounds within a small constant factor (vector growth).
//!
//! The counter is atomic, so one `&Budget` is shared by worker threads.

use crate::{Error, Result};
use std::sync::atomic::{AtomicU64, Ordering};

/// The default limit: 2 GiB.
pub const DEFAULT_MAX_MEMORY: u64 = 2 << 30;

/// A memory limit in bytes and the bytes charged against it so far.
#[derive(Debug)]
pub struct Budget {
    limit: u64,
    used: AtomicU64,
}

impl Default for Budget {
    /// A budget of [`DEFAULT_MAX_MEMORY`].
    fn default() -> Self {
        Budget::new(DEFAULT_MAX_MEMORY)
    }
}

impl Budget {
    /// A budget of `limit` bytes, nothing charged yet.
    pub const fn new(limit: u64) -> Self {
        Budget {
            limit,
            used: AtomicU64::new(0),
        }
    }

    /// A budget that never refuses (it still counts).
    pub const fn unlimited() -> Self {
        Budget::new(u64::MAX)
    }

    /// The limit in bytes.
    pub fn limit(&self) -> u64 {
        self.limit
    }

    /// Bytes charged and not yet released.
    pub fn used(&self) -> u64 {
        self.used.load(Ordering::Relaxed)
    }

    /// Bytes that can still be charged.
    pub fn remaining(&self) -> u64 {
        self.limit.saturating_sub(self.used())
    }

    /// Charge `bytes` for `what` (a few words naming the allocation, used in the error), or
    /// refuse without charging anything when that would exceed the limit: then
    /// [`Error::Budget`] names the budget, the request and the `--max-memory` option.
    pub fn charge(&self, what: &str, bytes: u64) -> Result<()> {
        let limit = self.limit;
        self.used
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |used| {
                used.checked_add(bytes).filter(|&total| total <= limit)
            })
            .map(|_| ())
            .map_err(|used| self.refusal(what, bytes, used))
    }

    /// Give back `bytes` charged earlier (saturating at zero).
    pub fn release(&self, bytes: u64) {
        let _ = self
            .used
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |used| {
                Some(used.saturating_sub(bytes))
            });
    }

    /// [`Budget::charge`] for an allocation that lives as long as the returned guard, which
    /// releases the bytes when dropped.
    pub fn hold(&self, what: &str, bytes: u64) -> Result<Held<'_>> {
        self.charge(what, bytes)?;
        Ok(Held {
            budget: self,
            bytes,
        })
    }

    /// The error for a refused charge of `bytes` with `used` already charged.
    fn refusal(&self, what: &str, bytes: u64, used: u64) -> Error {
        let in_use = if used > 0 {
            format!(" with {} in use", format_bytes(used))
        } else {
            String::new()
        };
        Error::Budget(format!(
            "over the memory budget of {}: {what} needs {}{in_use} (--max-memory)",
            format_bytes(self.limit),
            format_bytes(bytes)
        ))
    }
}

/// Bytes charged to a [`Budget`] until this is dropped (see [`Budget::hold`]).
#[derive(Debug)]
#[must_use = "the charge is released as soon as the guard is dropped"]
pub struct Held<'a> {
    budget: &'a Budget,
    bytes: u64,
}

impl<'a> Held<'a> {
    /// The budget the bytes are held on.
    pub fn budget(&self) -> &'a Budget {
        self.budget
    }

    /// The bytes held.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Charge `bytes` more for `what` to the same budget, held as long as this guard.
    pub fn grow(&mut self, what: &str, bytes: u64) -> Result<()> {
        self.budget.charge(what, bytes)?;
        self.bytes += bytes;
        Ok(())
    }
}

impl Drop for Held<'_> {
    fn drop(&mut self) {
        self.budget.release(self.bytes);
    }
}

/// The bytes of `count` values of `T` (saturating), for charging a vector before it is made.
pub fn bytes_of<T>(count: usize) -> u64 {
    (count as u64).saturating_mul(std::mem::size_of::<T>() as u64)
}

/// A byte count for people, in binary units: whole ones as such (`2 GiB`, `512 MiB`,
/// `194 B`), others to three significant digits (`9.31 GiB`, `14.7 MiB`).
pub fn format_bytes(bytes: u64) -> String {
    const UNITS: [&str; 7] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    if bytes == u64::MAX {
        return "unlimited".into();
    }
    let mut unit = 0;
    while unit + 1 < UNITS.len() && bytes >= 1 << (10 * (unit + 1)) {
        unit += 1;
    }
    let scale = 1u64 << (10 * unit);
    if bytes.is_multiple_of(scale) {
        return format!("{} {}", bytes / scale, UNITS[unit]);
    }
    let value = bytes as f64 / scale as f64;
    match value {
        v if v >= 99.95 => format!("{v:.0} {}", UNITS[unit]),
        v if v >= 9.995 => format!("{v:.1} {}", UNITS[unit]),
        v => format!("{v:.2} {}", UNITS[unit]),
    }
}
