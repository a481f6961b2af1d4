//! Output stage: PNG (8- or 16-bit, straight alpha as PNG requires) and `.npy` float32
//! `(height, width, 4)` premultiplied RGBA, unquantised.
//!
//! Files are written through a [`PendingOutput`]: a temporary file with a random name,
//! created exclusively (`O_EXCL`, so a symlink planted under that name is never followed) in
//! the target's folder, written, synced and renamed over the target. An error, or SIGINT or
//! SIGTERM in the command line, removes the temporary and leaves an existing target as it was.
//! A process killed outright (SIGKILL, a crash of the machine) cannot clean up: its temporary
//! stays, named `.NAME.prefilter-XXXXXXXX.tmp` beside the target, and can be deleted.

use crate::composite::{quantise, Image};
use crate::input::InputFile;
use crate::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The output format, from the file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// 8-bit RGBA PNG, straight alpha.
    Png8,
    /// 16-bit RGBA PNG, straight alpha.
    Png16,
    /// float32 `.npy`, premultiplied.
    Npy,
}

impl Format {
    /// `.png` (8-bit unless `png16`) or `.npy`; anything else is an error.
    pub fn from_path(path: &Path, png16: bool) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") if png16 => Ok(Format::Png16),
            Some("png") => Ok(Format::Png8),
            Some("npy") => Ok(Format::Npy),
            _ => Err(Error::Io(format!(
                "{}: output must end in .png or .npy",
                path.display()
            ))),
        }
    }
}

/// Straight-alpha channel values from a premultiplied pixel, each in [0, 1] (a pixel of
/// zero alpha gives 0 throughout, one of NaN alpha NaN, which [`quantise`] takes to 0).
#[cfg_attr(not(feature = "png"), allow(dead_code))]
#[inline(always)]
fn unpremultiply(p: [f32; 4]) -> [f32; 4] {
    let a = p[3].clamp(0.0, 1.0);
    if a <= 0.0 {
        return [0.0; 4];
    }
    [
        (p[0] / a).clamp(0.0, 1.0),
        (p[1] / a).clamp(0.0, 1.0),
        (p[2] / a).clamp(0.0, 1.0),
        a,
    ]
}

/// The straight-alpha samples of `image`, each channel `quantise(v, MAX)` cast by `sample`,
/// four per pixel in row order. Rows are converted in parallel on rayon's pool.
#[cfg(feature = "png")]
fn straight_samples<const MAX: u32, T: Copy + Default + Send>(
    image: &Image,
    sample: impl Fn(u32) -> T + Sync,
) -> Vec<T> {
    use rayon::prelude::*;
    const PIXELS_PER_TASK: usize = 1 << 14;
    let mut out = vec![[T::default(); 4]; image.data.len()];
    out.par_chunks_mut(PIXELS_PER_TASK)
        .zip(image.data.par_chunks(PIXELS_PER_TASK))
        .for_each(|(out, pixels)| {
            for (o, &p) in out.iter_mut().zip(pixels) {
                *o = unpremultiply(p).map(|v| sample(quantise(v, MAX as f32)));
            }
        });
    out.into_flattened()
}

/// Encode `image` in `format`.
pub fn encode(image: &Image, format: Format) -> Result<Vec<u8>> {
    match format {
        Format::Npy => Ok(encode_npy(image)),
        Format::Png8 | Format::Png16 => encode_png(image, format == Format::Png16),
    }
}

#[cfg(feature = "png")]
fn encode_png(image: &Image, sixteen: bool) -> Result<Vec<u8>> {
    use image::{ExtendedColorType, ImageEncoder};
    let mut out = Vec::new();
    let enc = image::codecs::png::PngEncoder::new(&mut out);
    let (w, h) = (image.width, image.height);
    let res = if sixteen {
        // The encoder takes 16-bit samples in native byte order.
        let samples = straight_samples::<65535, _>(image, |v| v as u16);
        let native: Vec<u8> = samples.iter().flat_map(|v| v.to_ne_bytes()).collect();
        enc.write_image(&native, w, h, ExtendedColorType::Rgba16)
    } else {
        let bytes = straight_samples::<255, _>(image, |v| v as u8);
        enc.write_image(&bytes, w, h, ExtendedColorType::Rgba8)
    };
    res.map_err(|e| Error::Io(format!("PNG encoding failed: {e}")))?;
    Ok(out)
}

#[cfg(not(feature = "png"))]
fn encode_png(_: &Image, _: bool) -> Result<Vec<u8>> {
    Err(Error::Io("PNG output needs the `png` feature".into()))
}

/// NumPy `.npy` version 1.0: little-endian float32, C order, shape `(height, width, 4)`.
fn encode_npy(image: &Image) -> Vec<u8> {
    let dict = format!(
        "{{'descr': '<f4', 'fortran_order': False, 'shape': ({}, {}, 4), }}",
        image.height, image.width
    );
    // Magic (6) + version (2) + header length (2) + header, padded with spaces to a multiple
    // of 64 and ended by a newline.
    let unpadded = 10 + dict.len() + 1;
    let header_len = unpadded.div_ceil(64) * 64 - 10;
    let mut out = Vec::with_capacity(10 + header_len + image.data.len() * 16);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header_len as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out.resize(10 + header_len - 1, b' ');
    out.push(b'\n');
    for p in &image.data {
        for v in p {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

/// Encode `image` as the extension of `path` says and write it atomically.
pub fn write(image: &Image, path: &Path, png16: bool) -> Result<()> {
    let bytes = encode(image, Format::from_path(path, png16)?)?;
    write_atomically(path, &bytes)
}

/// Write `bytes` to a temporary file beside `path`, then rename it into place.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    PendingOutput::create(path)?.commit(bytes)
}

/// [`Error::Io`] if `output` is the same file as `input` (the same canonical path, or on Unix
/// the same device and inode: a hard link or a symlink to it), before any work is done.
pub fn refuse_input_as_output(input: &InputFile, output: &Path) -> Result<()> {
    if input.is_same_file(output) {
        return Err(Error::Io(format!(
            "{}: the output is the input file {}; refusing to overwrite it",
            output.display(),
            input.path().display()
        )));
    }
    Ok(())
}

/// The temporaries of this process that are not yet renamed into place, for
/// [`abandon_pending_outputs`].
struct Pending {
    paths: Vec<PathBuf>,
    /// Set by [`abandon_pending_outputs`]: no temporary is created or renamed after it.
    abandoned: bool,
}

static PENDING: Mutex<Pending> = Mutex::new(Pending {
    paths: Vec::new(),
    abandoned: false,
});

fn pending() -> MutexGuard<'static, Pending> {
    // The list stays valid even if a thread panicked while holding it.
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

/// Remove every temporary a [`PendingOutput`] of this process still holds, and make every
/// later [`PendingOutput::create`] and [`PendingOutput::commit`] fail: for a signal handler
/// (on an ordinary thread, not in signal context) that is about to end the process. A target
/// is either left as it was or already completely replaced, never partly written.
pub fn abandon_pending_outputs() {
    let mut list = pending();
    list.abandoned = true;
    for path in list.paths.drain(..) {
        let _ = std::fs::remove_file(path);
    }
}

fn abandoned(target: &Path) -> Error {
    Error::Io(format!("{}: interrupted, not written", target.display()))
}

/// An output file on its way: a temporary beside the target, renamed over it by
/// [`commit`](Self::commit). Dropped without a commit, it removes the temporary.
///
/// Creating it before the work that produces the bytes checks early that the target's folder
/// is writable.
#[derive(Debug)]
pub struct PendingOutput {
    target: PathBuf,
    temp: Option<tempfile::NamedTempFile>,
}

impl PendingOutput {
    /// Create the temporary for `target`: `.NAME.prefilter-XXXXXXXX.tmp` in its folder, with a
    /// random part, created exclusively (never through an existing file or symlink).
    /// Errors: `target` is a directory, or its folder is not writable.
    pub fn create(target: &Path) -> Result<PendingOutput> {
        let io = |e: std::io::Error| Error::Io(format!("{}: {e}", target.display()));
        let name = target
            .file_name()
            .ok_or_else(|| Error::Io(format!("{}: not a file name", target.display())))?;
        if std::fs::metadata(target).is_ok_and(|m| m.is_dir()) {
            return Err(Error::Io(format!("{}: is a directory", target.display())));
        }
        let folder = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        // A recognisable name (the target's, cut short so the whole stays within NAME_MAX),
        // and a random part so that no name can be planted in advance.
        let mut short: String = name.to_string_lossy().chars().take(64).collect();
        short.insert(0, '.');
        short.push_str(".prefilter-");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&short).suffix(".tmp").rand_bytes(8);
        // The final file gets the permissions a plain `File::create` gives (0666 less the
        // umask), not tempfile's private 0600.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let mut list = pending();
        if list.abandoned {
            return Err(abandoned(target));
        }
        let temp = builder.tempfile_in(folder).map_err(io)?;
        list.paths.push(temp.path().to_path_buf());
        Ok(PendingOutput {
            target: target.to_path_buf(),
            temp: Some(temp),
        })
    }

    /// The target it will replace.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Write `bytes`, sync them to disk and rename the temporary over the target.
    pub fn commit(mut self, bytes: &[u8]) -> Result<()> {
        let target = self.target.clone();
        let io = |e: std::io::Error| Error::Io(format!("{}: {e}", target.display()));
        let mut temp = self
            .temp
            .take()
            .expect("a pending output holds its temporary");
        let written = temp
            .as_file_mut()
            .write_all(bytes)
            .and_then(|_| temp.as_file().sync_all());
        // From here on the list is held, so that an interruption either finds the temporary
        // still registered (and removes it) or finds the target complete.
        let mut list = pending();
        let temp_path = temp.path().to_path_buf();
        list.paths.retain(|p| *p != temp_path);
        if let Err(e) = written {
            drop(temp);
            return Err(io(e));
        }
        if list.abandoned {
            drop(temp);
            return Err(abandoned(&target));
        }
        temp.persist(&target).map_err(|e| io(e.error))?;
        drop(list);
        sync_folder(&target);
        Ok(())
    }
}

impl Drop for PendingOutput {
    fn drop(&mut self) {
        if let Some(temp) = self.temp.take() {
            // Removed while the list is held, so that an interruption cannot end the process
            // between taking it off the list and removing it.
            let mut list = pending();
            list.paths.retain(|p| p != temp.path());
            drop(temp);
        }
    }
}

/// Make a rename durable: sync the folder that holds `target` (Unix; elsewhere nothing).
fn sync_folder(target: &Path) {
    #[cfg(unix)]
    {
        let folder = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        // Best effort: the file itself is complete and in place either way.
        if let Ok(dir) = std::fs::File::open(folder) {
            let _ = dir.sync_all();
        }
    }
    #[cfg(not(unix))]
    let _ = target;
}

#[cfg(all(test, feature = "png"))]
mod tests {
    use super::*;

    /// The straightforward conversion: an early return for no alpha, a division per
    /// channel, a rounding per channel.
    fn reference(p: [f32; 4], max: f32) -> [u32; 4] {
        let a = p[3].clamp(0.0, 1.0);
        if a.is_nan() || a <= 0.0 {
            return [0; 4];
        }
        let s = [p[0] / a, p[1] / a, p[2] / a, a];
        s.map(|v| (v.clamp(0.0, 1.0) * max).round() as u32)
    }

    #[test]
    fn straight_samples_match_the_per_pixel_conversion() {
        let mut data = vec![
            [0.0; 4],
            [0.3, 0.2, 0.1, 0.0],
            [f32::NAN, 0.5, 0.5, 0.5],
            [0.5, 0.5, 0.5, f32::NAN],
            [1.5, -0.2, 0.7, 1.2],
            [1e-30, 2e-30, 3e-30, 4e-30],
            [0.25, 0.5, 0.75, 1.0],
        ];
        // Values at and next to the rounding points of 8 and 16 bits.
        for i in 0..4000u32 {
            let v = (i as f32 + 0.5) / 255.0 * 0.25 + (i % 7) as f32 * 1e-7;
            let a = 0.25 + (i % 3) as f32 * 0.3;
            data.push([v * a, (1.0 - v) * a, v.min(1.0) * a * 0.5, a]);
        }
        let image = Image {
            width: data.len() as u32,
            height: 1,
            data,
        };
        for (max, sixteen) in [(255.0, false), (65535.0, true)] {
            let got = match sixteen {
                false => straight_samples::<255, _>(&image, |v| v),
                true => straight_samples::<65535, _>(&image, |v| v),
            };
            for (i, p) in image.data.iter().enumerate() {
                assert_eq!(
                    got[4 * i..4 * i + 4],
                    reference(*p, max),
                    "pixel {p:?}, 16-bit {sixteen}"
                );
            }
        }
    }
}
