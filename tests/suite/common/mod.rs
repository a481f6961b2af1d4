//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// `../shared/fixtures/<sub>` if it exists. When it does not: under CI (the `CI` variable set)
/// the test fails; elsewhere it prints why and the caller skips.
pub fn shared_fixtures(sub: &str) -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/fixtures")).join(sub);
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var_os("CI").is_some() {
        panic!("{} is missing, and CI needs it", dir.display());
    }
    eprintln!("skipping: {} not found", dir.display());
    None
}

/// Every `.svg` under `dir`, sorted.
pub fn svg_files(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "svg") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The project's own fixture `svg-fixtures/<name>`.
pub fn project_fixture(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/svg-fixtures")).join(name)
}

/// A PNG decoded to premultiplied RGBA in [0, 1].
pub fn load_png_premultiplied(path: &std::path::Path) -> (u32, u32, Vec<[f32; 4]>) {
    let img = image::open(path).unwrap().to_rgba8();
    let (w, h) = img.dimensions();
    let data = img
        .pixels()
        .map(|p| {
            let a = p[3] as f32 / 255.0;
            [
                p[0] as f32 / 255.0 * a,
                p[1] as f32 / 255.0 * a,
                p[2] as f32 / 255.0 * a,
                a,
            ]
        })
        .collect();
    (w, h, data)
}

/// The share of pixels where some premultiplied channel differs by more than `threshold`.
pub fn share_of_pixels_off(a: &[[f32; 4]], b: &[[f32; 4]], threshold: f32) -> f64 {
    assert_eq!(a.len(), b.len());
    let off = a
        .iter()
        .zip(b)
        .filter(|(p, q)| (0..4).any(|i| (p[i] - q[i]).abs() > threshold))
        .count();
    off as f64 / a.len() as f64
}

/// The largest difference of any channel of any pixel of two images of one size.
pub fn max_channel_diff(a: &prefilter::Image, b: &prefilter::Image) -> f32 {
    assert_eq!(a.data.len(), b.data.len());
    a.data
        .iter()
        .zip(&b.data)
        .flat_map(|(p, q)| (0..4).map(move |c| (p[c] - q[c]).abs()))
        .fold(0.0, f32::max)
}

/// Render `scene` with `spec` at the default options.
pub fn render_method(scene: &prefilter::Scene, spec: &str) -> prefilter::Image {
    let method: prefilter::Method = spec.parse().unwrap_or_else(|e| panic!("{spec}: {e}"));
    prefilter::render(scene, &method, &prefilter::RenderOptions::default())
        .unwrap_or_else(|e| panic!("{spec}: {e}"))
}

/// The exact engine's render of `scene` (parsed from `text`) agrees with resvg's and with
/// tiny-skia's: at most 0.5% of pixels off by 64/255 (the resvg-suite tolerance) and 6% by
/// 3/255 (the references round to 8 bits inside shapes and sample edges 4 × 4).
pub fn assert_like_the_references(scene: &prefilter::Scene, text: &str) {
    let options = prefilter::RenderOptions::default();
    let ours = prefilter::pipeline::render_with_engine(
        scene,
        &mut prefilter::ExactEngine::new(),
        &options,
    )
    .unwrap();
    let resvg = prefilter::reference::render_resvg(text, scene, &options).unwrap();
    let tiny = render_method(scene, "tiny-skia");
    for (name, theirs) in [("resvg", &resvg), ("tiny-skia", &tiny)] {
        let coarse = share_of_pixels_off(&ours.data, &theirs.data, 64.0 / 255.0);
        let fine = share_of_pixels_off(&ours.data, &theirs.data, 3.0 / 255.0);
        eprintln!(
            "{name}: {:.3}% off by 64/255, {:.3}% by 3/255",
            coarse * 100.0,
            fine * 100.0
        );
        assert!(coarse <= 0.005, "{name}: {coarse}");
        assert!(fine <= 0.06, "{name}: {fine}");
    }
}

/// The scene methods agree on `scene`: the A-buffer equals supersampling the scene with
/// the same samples (to f32 rounding), and `exact-scene` is within 1.25/N of `ssaa:N:box`.
pub fn assert_scene_methods_agree(scene: &prefilter::Scene) {
    for (abuffer, ssaa) in [
        ("abuffer:16:grid", "ssaa:4:box:grid"),
        ("abuffer:16:rgss", "ssaa:4:box:rgss"),
    ] {
        let d = max_channel_diff(&render_method(scene, abuffer), &render_method(scene, ssaa));
        assert!(d <= 1e-6, "{abuffer} vs {ssaa}: {d}");
    }
    let d = max_channel_diff(
        &render_method(scene, "exact-scene"),
        &render_method(scene, "ssaa:32:box"),
    );
    eprintln!("max |exact-scene − ssaa:32:box| = {d:.5}");
    assert!(d <= 1.25 / 32.0, "{d}");
}

/// Standard base64 with padding.
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A PNG header (signature and IHDR with its CRC) claiming `w × h` pixels; no image data
/// follows.
pub fn png_header(w: u32, h: u32) -> Vec<u8> {
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend_from_slice(&w.to_be_bytes());
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 6, 0, 0, 0]);
    let mut b = b"\x89PNG\r\n\x1a\n\0\0\0\x0d".to_vec();
    b.extend_from_slice(&ihdr);
    b.extend_from_slice(&crc32(&ihdr).to_be_bytes());
    b
}

/// A PNG chunk: length, type, data and CRC.
pub fn png_chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
    let mut body = kind.to_vec();
    body.extend_from_slice(data);
    let mut out = (data.len() as u32).to_be_bytes().to_vec();
    out.extend_from_slice(&body);
    out.extend_from_slice(&crc32(&body).to_be_bytes());
    out
}

/// CRC-32 (ISO 3309, as PNG uses), bit by bit.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}
