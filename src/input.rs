//! Reading input files safely: only regular files, and never more than a size cap.
//!
//! A path given on the command line may name anything: a directory, `/dev/zero` (endless
//! zeros), `/dev/urandom` (endless noise), a FIFO (blocks until someone writes), a socket, or
//! a symlink to any of them. [`InputFile::open`] refuses all of these with one clear error and
//! without blocking:
//!
//! - the path is checked with `stat` first, so a device or FIFO is never even opened (opening
//!   some devices has side effects);
//! - it is then opened with `O_NONBLOCK | O_NOCTTY` on Unix (a FIFO swapped in after the
//!   check cannot block the open, a terminal cannot become the controlling one), and the
//!   *opened* handle's metadata is checked again, which closes the race between the check and
//!   the open;
//! - the size is checked against the cap before reading, and the cap is enforced while
//!   reading (`take(cap + 1)`), so a file that grows meanwhile is still refused.

use crate::{Error, Result};
use std::fs::{File, Metadata};
use std::io::Read;
use std::path::{Path, PathBuf};

/// The default cap on an input file's size: 256 MiB (`--max-input`).
pub const DEFAULT_MAX_INPUT: u64 = 256 << 20;

/// An input file, opened and checked: a regular file no larger than its cap.
#[derive(Debug)]
pub struct InputFile {
    path: PathBuf,
    file: File,
    metadata: Metadata,
    max_bytes: u64,
}

impl InputFile {
    /// Open `path` for reading if it is a regular file (symlinks followed) of at most
    /// `max_bytes` bytes. Errors ([`Error::Io`], naming the path): missing or unreadable, not
    /// a regular file, or over the cap (naming `--max-input`).
    pub fn open(path: &Path, max_bytes: u64) -> Result<InputFile> {
        let cannot_read =
            |e: std::io::Error| Error::Io(format!("cannot read {}: {e}", path.display()));
        // Refuse special files before opening them.
        let before = std::fs::metadata(path).map_err(cannot_read)?;
        refuse_special(path, &before)?;
        let file = open_without_blocking(path).map_err(cannot_read)?;
        // What was opened may not be what was checked: check the handle itself.
        let metadata = file.metadata().map_err(cannot_read)?;
        refuse_special(path, &metadata)?;
        if metadata.len() > max_bytes {
            return Err(over_limit(path, Some(metadata.len()), max_bytes));
        }
        Ok(InputFile {
            path: path.to_path_buf(),
            file,
            metadata,
            max_bytes,
        })
    }

    /// The path it was opened by.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Its size when it was opened, in bytes.
    pub fn len(&self) -> u64 {
        self.metadata.len()
    }

    /// Whether it was empty when it was opened.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether `other` names this same file: the same canonical path, or (on Unix) the same
    /// device and inode, which also catches hard links and symlinks to it.
    pub fn is_same_file(&self, other: &Path) -> bool {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            if let Ok(m) = std::fs::metadata(other) {
                if (m.dev(), m.ino()) == (self.metadata.dev(), self.metadata.ino()) {
                    return true;
                }
            }
        }
        same_canonical_path(&self.path, other)
    }

    /// Read all of it, at most the cap: the bytes.
    pub fn read_bytes(self) -> Result<Vec<u8>> {
        let cap = self.max_bytes;
        // The size at opening is only a hint for the allocation: the file may have changed.
        let hint = self.len().min(cap).saturating_add(1);
        let mut bytes = Vec::with_capacity(usize::try_from(hint).unwrap_or(0));
        (&self.file)
            .take(cap.saturating_add(1))
            .read_to_end(&mut bytes)
            .map_err(|e| Error::Io(format!("cannot read {}: {e}", self.path.display())))?;
        if bytes.len() as u64 > cap {
            return Err(over_limit(&self.path, None, cap));
        }
        Ok(bytes)
    }

    /// Read all of it as SVG text: [`Error::Svg`] if empty or not UTF-8 (a binary file).
    pub fn read_text(self) -> Result<String> {
        let bytes = self.read_bytes()?;
        if bytes.is_empty() {
            return Err(Error::Svg("empty file".into()));
        }
        String::from_utf8(bytes).map_err(|_| Error::Svg("not UTF-8 text (binary file?)".into()))
    }
}

/// The text of the SVG file at `path`, read only if it is a regular file of at most
/// `max_bytes` bytes (see [`InputFile::open`] and [`InputFile::read_text`]).
pub fn read_svg_text(path: &Path, max_bytes: u64) -> Result<String> {
    InputFile::open(path, max_bytes)?.read_text()
}

/// Whether two paths name the same existing file: the same canonical path, or (on Unix) the
/// same device and inode (hard links, symlinks).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            if (ma.dev(), ma.ino()) == (mb.dev(), mb.ino()) {
                return true;
            }
        }
    }
    same_canonical_path(a, b)
}

fn same_canonical_path(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

#[cfg(unix)]
fn open_without_blocking(path: &Path) -> std::io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY)
        .open(path)
}

#[cfg(not(unix))]
fn open_without_blocking(path: &Path) -> std::io::Result<File> {
    File::open(path)
}

/// [`Error::Io`] unless `metadata` is a regular file's.
fn refuse_special(path: &Path, metadata: &Metadata) -> Result<()> {
    if metadata.is_file() {
        return Ok(());
    }
    Err(Error::Io(format!(
        "{}: not a regular file ({}); only regular files are read",
        path.display(),
        file_kind(metadata)
    )))
}

/// What kind of file it is, in words.
fn file_kind(metadata: &Metadata) -> &'static str {
    let kind = metadata.file_type();
    if kind.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
        if kind.is_fifo() {
            return "a FIFO";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    "not a file"
}

/// The error for an input over its cap (`size` when known before reading).
fn over_limit(path: &Path, size: Option<u64>, cap: u64) -> Error {
    let what = match size {
        Some(n) => format!("{} is", format_bytes(n)),
        None => "more than that was read: it is".to_string(),
    };
    Error::Io(format!(
        "{}: {what} over the input limit of {} (--max-input)",
        path.display(),
        format_bytes(cap)
    ))
}

/// Binary units, largest first.
const BINARY_UNITS: [(u64, &str); 5] = [
    (1 << 50, "PiB"),
    (1 << 40, "TiB"),
    (1 << 30, "GiB"),
    (1 << 20, "MiB"),
    (1 << 10, "KiB"),
];

/// A byte count for a person: `256 MiB` when exact, `300.5 MiB (315097088 bytes)` when not,
/// `17 bytes` below 1 KiB.
pub fn format_bytes(n: u64) -> String {
    for (size, unit) in BINARY_UNITS {
        if n >= size {
            return if n.is_multiple_of(size) {
                format!("{} {unit}", n / size)
            } else {
                format!("{:.1} {unit} ({n} bytes)", n as f64 / size as f64)
            };
        }
    }
    if n == 1 {
        "1 byte".into()
    } else {
        format!("{n} bytes")
    }
}

/// A byte count as written on the command line: plain bytes (`1000000`), a number in
/// exponent form (`1e6`), or with a unit, binary (`KiB`, `MiB`, `GiB`, `TiB`) or decimal
/// (`kB`, `MB`, `GB`, `TB`), `B` for bytes; units are case-insensitive and may follow a
/// space (`256 MiB`, `1.5GiB`). The result must be a whole number of bytes, at least 1.
pub fn parse_byte_size(text: &str) -> std::result::Result<u64, String> {
    // Longest first, so that `mib` is not read as `b`.
    const UNITS: [(&str, u64); 10] = [
        ("kib", 1 << 10),
        ("mib", 1 << 20),
        ("gib", 1 << 30),
        ("tib", 1 << 40),
        ("kb", 1_000),
        ("mb", 1_000_000),
        ("gb", 1_000_000_000),
        ("tb", 1_000_000_000_000),
        ("b", 1),
        ("", 1),
    ];
    let trimmed = text.trim();
    let lower = trimmed.to_ascii_lowercase();
    let (number, unit) = UNITS
        .iter()
        .find_map(|&(suffix, unit)| {
            lower
                .strip_suffix(suffix)
                .map(|n| (trimmed[..n.len()].trim_end(), unit))
        })
        .unwrap_or((trimmed, 1));
    let bad = || {
        format!(
            "`{text}` is not a size in bytes (examples: 1000000, 1e6, 64KiB, 256MiB, 2GiB, 5MB)"
        )
    };
    // Whole numbers exactly (f64 would round those above 2^53), the rest through f64.
    let bytes = if !number.is_empty() && number.bytes().all(|b| b.is_ascii_digit()) {
        number
            .parse::<u64>()
            .ok()
            .and_then(|n| n.checked_mul(unit))
            .ok_or_else(|| format!("`{text}` is too large"))?
    } else {
        let value: f64 = number.parse().map_err(|_| bad())?;
        if !value.is_finite() || value < 0.0 {
            return Err(bad());
        }
        let bytes = value * unit as f64;
        if bytes >= u64::MAX as f64 {
            return Err(format!("`{text}` is too large"));
        }
        if bytes.fract() != 0.0 {
            return Err(format!("`{text}` is not a whole number of bytes"));
        }
        bytes as u64
    };
    if bytes == 0 {
        return Err(format!("`{text}`: the size must be at least 1 byte"));
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse() {
        for (text, want) in [
            ("1", 1),
            ("1000000", 1_000_000),
            ("1e6", 1_000_000),
            ("1E6", 1_000_000),
            ("2.5e3", 2500),
            ("256MiB", 256 << 20),
            ("256 MiB", 256 << 20),
            ("256mib", 256 << 20),
            ("2GiB", 2 << 30),
            ("1.5GiB", 3 << 29),
            ("64KiB", 64 << 10),
            ("1TiB", 1 << 40),
            ("5MB", 5_000_000),
            ("3kB", 3000),
            ("7GB", 7_000_000_000),
            ("2TB", 2_000_000_000_000),
            ("512B", 512),
            (" 12 ", 12),
            ("18446744073709551615", u64::MAX),
        ] {
            assert_eq!(parse_byte_size(text), Ok(want), "{text}");
        }
    }

    #[test]
    fn bad_sizes_are_refused() {
        for text in [
            "",
            " ",
            "MiB",
            "0",
            "0MiB",
            "-1",
            "-1MiB",
            "1.5",
            "0.1KiB",
            "NaN",
            "inf",
            "1e400",
            "abc",
            "12 apples",
            "1M",
            "1 G",
            "1e",
            "18446744073709551616",
            "16777216TiB",
            "1e20",
            "++1",
        ] {
            assert!(parse_byte_size(text).is_err(), "{text:?} was accepted");
        }
    }

    #[test]
    fn sizes_format() {
        assert_eq!(format_bytes(0), "0 bytes");
        assert_eq!(format_bytes(1), "1 byte");
        assert_eq!(format_bytes(1023), "1023 bytes");
        assert_eq!(format_bytes(1024), "1 KiB");
        assert_eq!(format_bytes(256 << 20), "256 MiB");
        assert_eq!(format_bytes(300 << 20), "300 MiB");
        assert_eq!(format_bytes(3 << 29), "1.5 GiB (1610612736 bytes)");
        assert_eq!(format_bytes(1025), "1.0 KiB (1025 bytes)");
    }

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("prefilter-input-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn regular_files_are_read_up_to_the_cap() {
        let dir = scratch("cap");
        let path = dir.join("a.svg");
        std::fs::write(&path, "<svg/>").unwrap();
        assert_eq!(read_svg_text(&path, 6).unwrap(), "<svg/>");
        let e = read_svg_text(&path, 5).unwrap_err().to_string();
        assert!(
            e.contains("6 bytes is over the input limit of 5 bytes (--max-input)"),
            "{e}"
        );
        std::fs::write(&path, "").unwrap();
        assert_eq!(
            read_svg_text(&path, 5),
            Err(Error::Svg("empty file".into()))
        );
        std::fs::write(&path, [0xff, 0xfe]).unwrap();
        assert!(matches!(read_svg_text(&path, 5), Err(Error::Svg(_))));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn directories_are_refused() {
        let dir = scratch("dir");
        let e = read_svg_text(&dir, DEFAULT_MAX_INPUT)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a regular file (a directory)"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_refused_without_reading() {
        for (dev, kind) in [
            ("/dev/zero", "character device"),
            ("/dev/null", "character device"),
        ] {
            let e = read_svg_text(Path::new(dev), DEFAULT_MAX_INPUT)
                .unwrap_err()
                .to_string();
            assert!(e.contains(kind), "{dev}: {e}");
        }
    }

    /// `/proc` files claim a size of 0 but have content: only the cap while reading stops them.
    #[cfg(target_os = "linux")]
    #[test]
    fn the_cap_holds_while_reading() {
        let path = Path::new("/proc/self/maps");
        let file = InputFile::open(path, 16).unwrap();
        assert_eq!(file.len(), 0);
        let e = file.read_bytes().unwrap_err().to_string();
        assert!(
            e.contains("over the input limit of 16 bytes (--max-input)"),
            "{e}"
        );
    }

    #[test]
    fn the_same_file_is_recognised() {
        let dir = scratch("same");
        let a = dir.join("a.svg");
        std::fs::write(&a, "<svg/>").unwrap();
        let file = InputFile::open(&a, 100).unwrap();
        assert!(file.is_same_file(&a));
        assert!(file.is_same_file(&dir.join(".").join("a.svg")));
        assert!(!file.is_same_file(&dir.join("b.svg")));
        std::fs::write(dir.join("c.svg"), "<svg/>").unwrap();
        assert!(!file.is_same_file(&dir.join("c.svg")));
        #[cfg(unix)]
        {
            std::fs::hard_link(&a, dir.join("hard.png")).unwrap();
            std::os::unix::fs::symlink(&a, dir.join("soft.png")).unwrap();
            assert!(file.is_same_file(&dir.join("hard.png")));
            assert!(file.is_same_file(&dir.join("soft.png")));
            assert!(same_file(&dir.join("hard.png"), &dir.join("soft.png")));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
