//! Output stage: PNG (8- or 16-bit, straight alpha as PNG requires) and `.npy` float32
//! `(height, width, 4)` premultiplied RGBA, unquantised.
//!
//! Files are written to a temporary name beside the target and renamed into place, so an
//! error never leaves a partial output file behind.

use crate::composite::Image;
use crate::{Error, Result};
use std::io::Write;
use std::path::Path;

/// The output format, from the file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Png8,
    Png16,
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

/// Straight-alpha channel values from a premultiplied pixel, each in [0, 1].
#[cfg_attr(not(feature = "png"), allow(dead_code))]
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
        let native: Vec<u8> = image
            .data
            .iter()
            .flat_map(|&p| unpremultiply(p).map(|v| (v * 65535.0).round() as u16))
            .flat_map(u16::to_ne_bytes)
            .collect();
        enc.write_image(&native, w, h, ExtendedColorType::Rgba16)
    } else {
        let bytes: Vec<u8> = image
            .data
            .iter()
            .flat_map(|&p| unpremultiply(p).map(|v| (v * 255.0).round() as u8))
            .collect();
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
    let io = |e: std::io::Error| Error::Io(format!("{}: {e}", path.display()));
    let name = path
        .file_name()
        .ok_or_else(|| Error::Io(format!("{}: not a file name", path.display())))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|_| f.sync_all()))
        .and_then(|_| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}
