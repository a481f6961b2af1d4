//! `<image>`: PNG, JPEG, GIF and WebP from `data:` URLs, SVG images, placement by
//! `preserveAspectRatio`, `image-rendering`, and the box filter of downscaled images; files
//! only under `--resources`; decompression bombs refused.
//!
//! Against resvg (`raster-images`: the same decoders for JPEG (zune-jpeg), GIF and WebP,
//! the png crate for PNG), at the tolerance of `silent.rs`: at most 0.5% of pixels off by
//! more than 64/255 in a premultiplied channel. resvg samples an image at each pixel's
//! centre (bicubic for smooth rendering, nearest for pixelated) where we average the
//! reconstruction over the pixel's preimage (bilinear for smooth), so the two agree where
//! the image is smooth or magnified onto whole pixels, and differ by design where it is
//! downscaled (resvg aliases). JPEG goes through the same decoder in both, so it gets no
//! looser bound. The ground truth for the downscaled checkerboard is its mean (a closed
//! form), with `supersample:64:box` beside it.
//!
//! The fixtures in `svg-fixtures/images/` are written by [`fixtures`];
//! `fixtures_are_what_this_file_generates` keeps them so (set `PREFILTER_WRITE_FIXTURES=1`
//! to rewrite them).

use crate::common::{self, base64, png_chunk, png_header};
use crate::support::run::{self, Run};
use image::{ExtendedColorType, ImageEncoder, ImageFormat};
use prefilter::reference::render_resvg;
use prefilter::{Image, RenderOptions};
use std::path::Path;

const NS: &str = r#"xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink""#;
const THRESHOLD: f32 = 64.0 / 255.0;
const MAX_SHARE_OFF: f64 = 0.005;

/// `rgba` (straight alpha) encoded in `format`; JPEG drops alpha.
fn encode(format: ImageFormat, w: u32, h: u32, rgba: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let rgba8 = ExtendedColorType::Rgba8;
    match format {
        ImageFormat::Png => {
            image::codecs::png::PngEncoder::new(&mut out).write_image(rgba, w, h, rgba8)
        }
        ImageFormat::Jpeg => {
            let rgb: Vec<u8> = rgba.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
            image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 90).write_image(
                &rgb,
                w,
                h,
                ExtendedColorType::Rgb8,
            )
        }
        ImageFormat::Gif => {
            image::codecs::gif::GifEncoder::new(&mut out).write_image(rgba, w, h, rgba8)
        }
        ImageFormat::WebP => {
            image::codecs::webp::WebPEncoder::new_lossless(&mut out).write_image(rgba, w, h, rgba8)
        }
        f => panic!("no encoder for {f:?}"),
    }
    .unwrap();
    out
}

/// A smooth 16 × 16 picture: colour ramps, alpha from 1 down to about 0.4 unless opaque.
fn smooth(opaque: bool) -> Vec<u8> {
    let mut out = Vec::new();
    for j in 0..16u32 {
        for i in 0..16u32 {
            let a = if opaque { 255 } else { 255 - (i + j) * 5 };
            out.extend_from_slice(&[
                (i * 16) as u8,
                (j * 16) as u8,
                (200 - i * 4 - j * 4) as u8,
                a as u8,
            ]);
        }
    }
    out
}

/// `w × h` texels of strong, varied colours (a hash of the position).
fn blocks(w: u32, h: u32) -> Vec<u8> {
    let mut out = Vec::new();
    for j in 0..h {
        for i in 0..w {
            let k = (i * 7919 + j * 104729) % 251;
            out.extend_from_slice(&[
                (k * 37 % 256) as u8,
                (k * 91 % 256) as u8,
                (k * 53 % 256) as u8,
                255,
            ]);
        }
    }
    out
}

/// A `n × n` checkerboard of one-texel black and white squares.
fn checkerboard(n: u32) -> Vec<u8> {
    let mut out = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let v = if (i + j) % 2 == 0 { 255 } else { 0 };
            out.extend_from_slice(&[v, v, v, 255]);
        }
    }
    out
}

fn data_url(mime: &str, bytes: &[u8]) -> String {
    format!("data:{mime};base64,{}", base64(bytes))
}

fn svg(w: u32, h: u32, body: &str) -> String {
    format!("<svg {NS} width=\"{w}\" height=\"{h}\">\n{body}\n</svg>\n")
}

/// A 128 × 128 document with a light background (transparency shows against it).
fn on_background(body: &str) -> String {
    svg(
        128,
        128,
        &format!("<rect width=\"128\" height=\"128\" fill=\"#eee\"/>\n{body}"),
    )
}

/// The `preserveAspectRatio` values: `none`, and every alignment with meet and slice.
fn aspect_values() -> Vec<String> {
    let mut out = vec!["none".to_string()];
    for slice in ["meet", "slice"] {
        for y in ["YMin", "YMid", "YMax"] {
            for x in ["xMin", "xMid", "xMax"] {
                out.push(format!("{x}{y} {slice}"));
            }
        }
    }
    out
}

/// A 16 × 8 image (2:1) of `blocks`, nearest texels, into a 48 × 48 viewport at (8, 8) with
/// `par`: every scale and offset is whole pixels, so nearest texels cover whole pixels.
fn aspect_document(par: &str) -> String {
    let url = data_url(
        "image/png",
        &encode(ImageFormat::Png, 16, 8, &blocks(16, 8)),
    );
    svg(
        64,
        64,
        &format!(
            "<rect width=\"64\" height=\"64\" fill=\"#eee\"/>\n<image x=\"8\" y=\"8\" width=\"48\" height=\"48\" preserveAspectRatio=\"{par}\" image-rendering=\"optimizeSpeed\" href=\"{url}\"/>"
        ),
    )
}

/// The nested SVG image's document: shapes and a gradient on a 64 × 48 canvas.
fn inner_svg() -> String {
    svg(
        64,
        48,
        r##"<defs><linearGradient id="g"><stop offset="0" stop-color="gold"/><stop offset="1" stop-color="purple"/></linearGradient></defs>
<rect x="2" y="2" width="60" height="44" fill="url(#g)"/>
<circle cx="32" cy="24" r="16" fill="teal" stroke="navy" stroke-width="3"/>"##,
    )
}

/// The project's image fixtures: file stem and text.
fn fixtures() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (name, format, mime, opaque) in [
        ("png", ImageFormat::Png, "image/png", false),
        ("jpeg", ImageFormat::Jpeg, "image/jpeg", true),
        ("gif", ImageFormat::Gif, "image/gif", true),
        ("webp", ImageFormat::WebP, "image/webp", false),
    ] {
        let url = data_url(mime, &encode(format, 16, 16, &smooth(opaque)));
        let body = format!(
            "<image x=\"8\" y=\"8\" width=\"112\" height=\"112\" href=\"{url}\"/>\n\
             <image x=\"84\" y=\"4\" width=\"40\" height=\"40\" opacity=\"0.6\" transform=\"rotate(20 104 24)\" href=\"{url}\"/>"
        );
        out.push((name.to_string(), on_background(&body)));
    }
    let url = data_url("image/png", &encode(ImageFormat::Png, 8, 8, &blocks(8, 8)));
    out.push((
        "pixelated".into(),
        on_background(&format!(
            "<image width=\"128\" height=\"128\" style=\"image-rendering: pixelated\" href=\"{url}\"/>"
        )),
    ));
    // 256 × 256 one-texel checkerboards at 1/8 scale: smooth and pixelated.
    let url = data_url(
        "image/png",
        &encode(ImageFormat::Png, 256, 256, &checkerboard(256)),
    );
    out.push((
        "downscale".into(),
        svg(
            96,
            48,
            &format!(
                "<image x=\"8\" y=\"8\" width=\"32\" height=\"32\" href=\"{url}\"/>\n\
                 <image x=\"56\" y=\"8\" width=\"32\" height=\"32\" image-rendering=\"optimizeSpeed\" href=\"{url}\"/>"
            ),
        ),
    ));
    let inner = inner_svg();
    let percent: String = inner
        .chars()
        .map(|c| match c {
            '<' => "%3C".to_string(),
            '>' => "%3E".to_string(),
            '#' => "%23".to_string(),
            '"' => "%22".to_string(),
            '\n' => "%0A".to_string(),
            '%' => "%25".to_string(),
            c => c.to_string(),
        })
        .collect();
    out.push((
        "nested".into(),
        on_background(&format!(
            "<image x=\"4\" y=\"4\" width=\"120\" height=\"56\" href=\"{}\"/>\n\
             <image x=\"4\" y=\"68\" width=\"56\" height=\"56\" preserveAspectRatio=\"xMinYMid slice\" href=\"data:image/svg+xml,{percent}\"/>\n\
             <image x=\"68\" y=\"68\" width=\"56\" height=\"56\" preserveAspectRatio=\"none\" opacity=\"0.5\" href=\"{}\"/>",
            data_url("image/svg+xml", inner.as_bytes()),
            data_url("image/svg+xml", inner.as_bytes()),
        )),
    ));
    out
}

fn fixture(name: &str) -> String {
    let (_, text) = fixtures().into_iter().find(|(n, _)| n == name).unwrap();
    text
}

#[test]
fn fixtures_are_what_this_file_generates() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("svg-fixtures/images");
    let write = std::env::var_os("PREFILTER_WRITE_FIXTURES").is_some();
    for (name, text) in fixtures() {
        let path = dir.join(format!("{name}.svg"));
        if write {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&path, &text).unwrap();
        }
        let committed =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(committed == text, "{name}.svg differs from its generator");
    }
}

/// Our render (`spec`) and resvg's of `text`, with what the reader reported.
fn ours_and_resvg(text: &str, spec: &str) -> (Image, Image, Vec<String>) {
    let doc = prefilter::svg::parse(text).unwrap();
    let options = RenderOptions::default();
    let ours = common::render_method(&doc.scene, spec);
    let theirs = render_resvg(text, &doc.scene, &options).unwrap();
    (ours, theirs, doc.unsupported)
}

/// The share of pixels off by 64/255 and by 3/255, and the largest difference.
fn compare(a: &Image, b: &Image) -> (f64, f64, f32) {
    (
        common::share_of_pixels_off(&a.data, &b.data, THRESHOLD),
        common::share_of_pixels_off(&a.data, &b.data, 3.0 / 255.0),
        common::max_channel_diff(a, b),
    )
}

fn assert_like_resvg(name: &str, text: &str) {
    let (ours, theirs, reported) = ours_and_resvg(text, "exact");
    let (coarse, fine, max) = compare(&ours, &theirs);
    eprintln!(
        "{name:<10} vs resvg: {:.3}% off by 64/255, {:.3}% by 3/255, max {max:.4}",
        coarse * 100.0,
        fine * 100.0
    );
    assert!(reported.is_empty(), "{name}: reported {reported:?}");
    assert!(
        coarse <= MAX_SHARE_OFF,
        "{name}: {:.3}% off",
        coarse * 100.0
    );
}

#[test]
fn each_format_matches_resvg() {
    for name in ["png", "jpeg", "gif", "webp", "pixelated"] {
        assert_like_resvg(name, &fixture(name));
    }
    // Magnified onto whole pixels with nearest texels, both draw the texels themselves:
    // only resvg's 8-bit rounding differs.
    let (ours, theirs, _) = ours_and_resvg(&fixture("pixelated"), "exact");
    let max = common::max_channel_diff(&ours, &theirs);
    assert!(max <= 1.5 / 255.0, "pixelated: {max}");
}

#[test]
fn every_preserve_aspect_ratio_matches_resvg() {
    for par in aspect_values() {
        let (ours, theirs, reported) = ours_and_resvg(&aspect_document(&par), "exact");
        let max = common::max_channel_diff(&ours, &theirs);
        eprintln!("preserveAspectRatio=\"{par}\": max {max:.4}");
        assert!(reported.is_empty(), "{par}: {reported:?}");
        // Whole-pixel placement and viewport clip: the same pixels up to 8-bit rounding.
        assert!(max <= 1.5 / 255.0, "{par}: {max}");
        // And the image is there: a sixth of the canvas or more differs from the
        // background (meet fills 48 × 24 of its 64 × 64).
        let drawn = ours
            .data
            .iter()
            .filter(|p| (p[0] - 238.0 / 255.0).abs() > 0.05 || (p[1] - 238.0 / 255.0).abs() > 0.05)
            .count();
        assert!(drawn * 6 >= ours.data.len(), "{par}: {drawn} pixels drawn");
    }
}

#[test]
fn every_method_draws_images() {
    let text = fixture("png");
    let doc = prefilter::svg::parse(&text).unwrap();
    let exact = common::render_method(&doc.scene, "exact");
    let theirs = render_resvg(&text, &doc.scene, &RenderOptions::default()).unwrap();
    // Pixels at least 2 px inside the upright image's edges and clear of the rotated one:
    // every method gives them the same box-filtered colour.
    let inside =
        |x: u32, y: u32| (10..118).contains(&x) && (10..118).contains(&y) && !(x >= 78 && y <= 50);
    for spec in [
        "point",
        "supersample:16:box",
        "exact-scene",
        "abuffer:16:grid",
        "ssaa:4:box",
        "cone",
        "fxaa",
        "tiny-skia",
    ] {
        let img = common::render_method(&doc.scene, spec);
        let (coarse, fine, max) = compare(&img, &theirs);
        let mut interior = 0.0f32;
        for y in 0..128 {
            for x in 0..128 {
                if inside(x, y) {
                    let (p, q) = (img.pixel(x, y), exact.pixel(x, y));
                    interior = (0..4).map(|c| (p[c] - q[c]).abs()).fold(interior, f32::max);
                }
            }
        }
        eprintln!(
            "{spec:<20} vs resvg: {:.3}% off by 64/255, {:.3}% by 3/255, max {max:.4}; interior vs exact {interior:.2e}",
            coarse * 100.0,
            fine * 100.0
        );
        assert!(
            coarse <= MAX_SHARE_OFF,
            "{spec}: {:.3}% off",
            coarse * 100.0
        );
        // FXAA blends along luminance edges it finds, a smooth image has none. tiny-skia's
        // pattern samples the bilinear reconstruction once a pixel, in 8 bits.
        let bound = if spec == "tiny-skia" {
            2.0 / 255.0
        } else {
            1e-5
        };
        assert!(
            interior <= bound,
            "{spec}: interior differs from exact by {interior}"
        );
    }
}

#[test]
fn a_downscaled_checkerboard_averages_to_its_mean() {
    let text = fixture("downscale");
    let (ours, theirs, _) = ours_and_resvg(&text, "exact");
    let doc = prefilter::svg::parse(&text).unwrap();
    let truth = common::render_method(&doc.scene, "supersample:64:box");
    // The mean of black and white, blended in sRGB: 1/2 in every channel.
    let mut worst = [0.0f32; 2];
    let mut resvg_worst = 0.0f32;
    for (k, x0) in [8u32, 56].into_iter().enumerate() {
        for y in 8..40 {
            for x in x0..x0 + 32 {
                let p = ours.pixel(x, y);
                let d = (0..3)
                    .map(|c| (p[c] - 0.5).abs())
                    .fold((p[3] - 1.0).abs(), f32::max);
                // The smooth image's edge pixels see the padded edge texels (which do
                // not alternate), so its first and last rows and columns are left out.
                let edge = x == x0 || x == x0 + 31 || y == 8 || y == 39;
                if k == 1 || !edge {
                    worst[k] = worst[k].max(d);
                }
                let q = theirs.pixel(x, y);
                resvg_worst = (0..3)
                    .map(|c| (q[c] - 0.5).abs())
                    .fold(resvg_worst, f32::max);
            }
        }
    }
    let vs_truth = common::max_channel_diff(&ours, &truth);
    eprintln!(
        "downscale 1/8: |ours − ½| ≤ {:.2e} (smooth), {:.2e} (pixelated); \
         |ours − supersample:64:box| ≤ {vs_truth:.2e}; |resvg − ½| up to {resvg_worst:.3}",
        worst[0], worst[1]
    );
    // Texels are kept to 2⁻¹⁶.
    assert!(worst[0] <= 1e-4 && worst[1] <= 1e-4, "{worst:?}");
    assert!(vs_truth <= 1e-3, "{vs_truth}");
    // Blended in linear light the mean is half the light, encoded back to sRGB.
    let linear = RenderOptions {
        color_space: prefilter::ColorSpace::Linear,
        ..RenderOptions::default()
    };
    let method: prefilter::Method = "exact".parse().unwrap();
    let img = prefilter::render(&doc.scene, &method, &linear).unwrap();
    let want = prefilter::linear_to_srgb(0.5);
    for (x, y) in [(60, 12), (70, 30), (20, 20)] {
        let p = img.pixel(x, y);
        assert!(
            (p[0] - want).abs() < 1e-4 && p[3] == 1.0,
            "({x}, {y}): {p:?} vs {want}"
        );
    }
}

#[test]
fn svg_images_match_resvg_and_the_same_content_inline() {
    assert_like_resvg("nested", &fixture("nested"));
    // An SVG image placed at (32, 32) 64 × 48 is the same drawing as a nested viewport.
    let inner = inner_svg();
    let inner_body = &inner[inner.find('>').unwrap() + 1..inner.rfind("</svg>").unwrap()];
    let as_image = svg(
        128,
        128,
        &format!(
            "<image x=\"32\" y=\"32\" width=\"64\" height=\"48\" href=\"{}\"/>",
            data_url("image/svg+xml", inner.as_bytes())
        ),
    );
    let inline = svg(
        128,
        128,
        &format!("<svg x=\"32\" y=\"32\" width=\"64\" height=\"48\">{inner_body}</svg>"),
    );
    let a = prefilter::svg::parse(&as_image).unwrap();
    let b = prefilter::svg::parse(&inline).unwrap();
    assert!(a.unsupported.is_empty(), "{:?}", a.unsupported);
    let d = common::max_channel_diff(
        &common::render_method(&a.scene, "exact"),
        &common::render_method(&b.scene, "exact"),
    );
    assert!(d <= 1e-5, "image vs inline: {d}");
    // Nested past the depth limit: the innermost levels are skipped with a warning, the
    // others drawn.
    let mut doc = svg(64, 64, r#"<rect width="64" height="64" fill="red"/>"#);
    for _ in 0..prefilter::svg::MAX_IMAGE_DEPTH + 1 {
        doc = svg(
            64,
            64,
            &format!(
                "<rect width=\"8\" height=\"8\" fill=\"blue\"/><image width=\"64\" height=\"64\" href=\"{}\"/>",
                data_url("image/svg+xml", doc.as_bytes())
            ),
        );
    }
    let parsed = prefilter::svg::parse(&doc).unwrap();
    assert!(
        parsed
            .unsupported
            .iter()
            .any(|k| k.contains("nested more than")),
        "{:?}",
        parsed.unsupported
    );
    let img = common::render_method(&parsed.scene, "exact");
    assert_eq!(img.pixel(2, 2), [0.0, 0.0, 1.0, 1.0]);
    assert_eq!(img.pixel(40, 40), [0.0; 4], "the red square is 9 deep");
}

/// The image paints of a document's items, with each item's device bounds.
fn image_items(text: &str) -> Vec<(prefilter::ImageFilter, (glam::DVec2, glam::DVec2))> {
    let doc = prefilter::svg::parse(text).unwrap();
    doc.scene
        .shapes()
        .iter()
        .filter_map(|s| match &s.paint {
            prefilter::Paint::Image(i) => {
                let (lo, hi) = s.path.bounds().unwrap();
                let (a, b) = (
                    s.transform.transform_point2(lo),
                    s.transform.transform_point2(hi),
                );
                Some((i.filter, (a.min(b), a.max(b))))
            }
            _ => None,
        })
        .collect()
}

#[test]
fn sizes_and_rendering_modes_follow_the_attributes() {
    use prefilter::ImageFilter::{Bilinear, Nearest};
    let url = data_url(
        "image/png",
        &encode(ImageFormat::Png, 16, 8, &blocks(16, 8)),
    );
    let at = |attrs: &str| image_items(&svg(100, 100, &format!("<image {attrs} href=\"{url}\"/>")));
    let rect =
        |x0: f64, y0: f64, x1: f64, y1: f64| (glam::DVec2::new(x0, y0), glam::DVec2::new(x1, y1));
    // The image's own size; one side given scales the other; both given, meet in the
    // middle; slice: the drawn rectangle is the viewport.
    for (attrs, want) in [
        ("", rect(0.0, 0.0, 16.0, 8.0)),
        ("x=\"2\" width=\"32\"", rect(2.0, 0.0, 34.0, 16.0)),
        ("height=\"4\" width=\"auto\"", rect(0.0, 0.0, 8.0, 4.0)),
        ("width=\"32\" height=\"32\"", rect(0.0, 8.0, 32.0, 24.0)),
        (
            "width=\"32\" height=\"32\" preserveAspectRatio=\"xMinYMin slice\"",
            rect(0.0, 0.0, 32.0, 32.0),
        ),
    ] {
        assert_eq!(at(attrs), vec![(Bilinear, want)], "{attrs}");
    }
    // No size, nothing drawn.
    assert!(at("width=\"0\"").is_empty());
    // image-rendering: the SVG 1.1 keywords as attributes (CSS's own only in CSS, as usvg),
    // inherited.
    assert_eq!(at("image-rendering=\"optimizeSpeed\"")[0].0, Nearest);
    assert_eq!(at("image-rendering=\"pixelated\"")[0].0, Bilinear);
    assert_eq!(at("style=\"image-rendering: crisp-edges\"")[0].0, Nearest);
    assert_eq!(at("image-rendering=\"optimizeQuality\"")[0].0, Bilinear);
    let inherited = image_items(&svg(
        100,
        100,
        &format!("<g style=\"image-rendering: pixelated\"><image href=\"{url}\"/></g>"),
    ));
    assert_eq!(inherited[0].0, Nearest);
}

#[test]
fn extreme_transforms_draw_without_failing() {
    // Preimages of 10⁻²⁰⁰ texel and of 10²⁰⁰ texels (cut to the image), and a corner
    // that overflows: every method finishes, with finite values.
    let url = data_url("image/png", &encode(ImageFormat::Png, 4, 4, &blocks(4, 4)));
    for t in [
        "scale(1e200)",
        "scale(1e-200)",
        "matrix(1e300 1e300 -1e300 1e300 0 0)",
        "translate(-1e300 0)",
    ] {
        let doc = prefilter::svg::parse(&svg(
            32,
            32,
            &format!("<image width=\"16\" height=\"16\" transform=\"{t}\" href=\"{url}\"/>"),
        ))
        .unwrap();
        for spec in ["exact", "exact-scene", "abuffer:16:grid", "point"] {
            let method: prefilter::Method = spec.parse().unwrap();
            // The scaled ones render; the overflowing ones may be refused (as geometry
            // that becomes non-finite), never drawn with NaNs.
            match prefilter::render(&doc.scene, &method, &RenderOptions::default()) {
                Ok(img) => assert!(
                    img.data
                        .iter()
                        .flatten()
                        .all(|v| v.is_finite() && (0.0..=1.0).contains(v)),
                    "{t} {spec}"
                ),
                Err(e) => assert!(!t.starts_with("scale"), "{t} {spec}: {e}"),
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Through the command line: what is read, and bombs.

/// Exit status and stderr lines of `prefilter render` on `svg` (written to `dir/in.svg`).
fn render_cli(dir: &Path, svg: &str, args: &[&str]) -> (Run, Option<Vec<f32>>) {
    let input = dir.join("in.svg");
    std::fs::write(&input, svg).unwrap();
    let out = dir.join("out.npy");
    let _ = std::fs::remove_file(&out);
    let r = run::render(&input, &out, args);
    assert!(!r.timed_out, "hang: {:?}", r.elapsed);
    let lines = r.stderr_lines();
    assert!(
        lines
            .iter()
            .all(|l| l.starts_with("warning: ") || l.starts_with("error: ")),
        "stderr {:?}",
        r.stderr
    );
    let picture = (r.status == Some(0)).then(|| run::read_npy(&out).unwrap().1);
    (r, picture)
}

fn error_line(r: &Run) -> String {
    assert_eq!(r.status, Some(1), "stderr {:?}", r.stderr);
    let errors: Vec<&str> = r
        .stderr_lines()
        .into_iter()
        .filter(|l| l.starts_with("error: "))
        .collect();
    assert_eq!(errors.len(), 1, "stderr {:?}", r.stderr);
    assert!(!errors[0].contains("panicked"), "{}", errors[0]);
    errors[0].to_string()
}

#[test]
fn files_are_read_only_inside_the_resources_directory() {
    let d = run::scratch("images", "resources");
    let dir = d.join("res");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    let green = encode(ImageFormat::Png, 2, 2, &[0, 255, 0, 255].repeat(4));
    let red = encode(ImageFormat::Png, 2, 2, &[255, 0, 0, 255].repeat(4));
    std::fs::write(dir.join("sub/ok.png"), &green).unwrap();
    std::fs::write(d.join("secret.png"), &red).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(d.join("secret.png"), dir.join("link.png")).unwrap();
    let res = dir.to_str().unwrap();
    let doc = |href: &str| {
        svg(
            16,
            16,
            &format!("<image width=\"16\" height=\"16\" href=\"{href}\"/>"),
        )
    };
    // Inside: drawn.
    let (r, p) = render_cli(&d, &doc("sub/ok.png"), &["--resources", res]);
    let p = p.unwrap_or_else(|| panic!("stderr {:?}", r.stderr));
    assert_eq!(&p[4 * 8 * 16 + 32..][..4], &[0.0, 1.0, 0.0, 1.0]);
    assert!(r.stderr.is_empty(), "{:?}", r.stderr);
    // Everything else: skipped with one warning, nothing drawn.
    let secret = d.join("secret.png");
    let mut refused = vec![
        "../secret.png".to_string(),
        "sub/../../secret.png".into(),
        secret.display().to_string(),
        format!("file://{}", secret.display()),
        "http://localhost/secret.png".into(),
        "/etc/passwd".into(),
        "sub%2F..%2F..%2Fsecret.png".into(),
        "missing.png".into(),
    ];
    if cfg!(unix) {
        refused.push("link.png".into());
    }
    for href in &refused {
        let (r, p) = render_cli(&d, &doc(href), &["--resources", res]);
        let p = p.unwrap_or_else(|| panic!("{href}: stderr {:?}", r.stderr));
        assert!(p.iter().all(|&v| v == 0.0), "{href}: drawn");
        let lines = r.stderr_lines();
        assert!(
            lines.len() == 1 && lines[0].contains("image"),
            "{href}: {lines:?}"
        );
    }
    // Without --resources even a file inside is not read.
    std::fs::copy(dir.join("sub/ok.png"), d.join("ok.png")).unwrap();
    let (r, p) = render_cli(&d, &doc("ok.png"), &[]);
    assert!(p.unwrap().iter().all(|&v| v == 0.0));
    assert!(r.stderr.contains("--resources"), "{:?}", r.stderr);
    // A file over --max-input is an error, as the input would be.
    let big = encode(ImageFormat::Png, 64, 64, &blocks(64, 64));
    assert!(big.len() > 4096, "{} bytes", big.len());
    std::fs::write(dir.join("big.png"), &big).unwrap();
    let e = error_line(
        &render_cli(
            &d,
            &doc("big.png"),
            &["--resources", res, "--max-input", "4096"],
        )
        .0,
    );
    assert!(e.contains("--max-input"), "{e}");
    // --resources must name a directory.
    let e = error_line(&render_cli(&d, &doc("sub/ok.png"), &["--resources", "/nonexistent-dir"]).0);
    assert!(e.contains("not a directory"), "{e}");
}

#[test]
fn decompression_bombs_are_refused_before_decoding() {
    let d = run::scratch("images", "bombs");
    let doc = |url: &str| {
        svg(64, 64, &format!("<rect width=\"8\" height=\"8\"/><image width=\"64\" height=\"64\" href=\"{url}\"/>"))
    };
    // A PNG claiming 10⁵ × 10⁵ texels (a header, the start of its data, its end): the
    // memory budget refuses it.
    let mut claim = png_header(100_000, 100_000);
    claim.extend(png_chunk(
        b"IDAT",
        &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
    ));
    claim.extend(png_chunk(b"IEND", &[]));
    let e = error_line(&render_cli(&d, &doc(&data_url("image/png", &claim)), &[]).0);
    assert!(
        e.contains("memory budget") && e.contains("100000 × 100000"),
        "{e}"
    );
    // A real one: 8000 × 8000 zeros deflate to about a megabyte (256 MB decoded).
    let zeros = vec![0u8; 8000 * 8000 * 4];
    let bomb = encode(ImageFormat::Png, 8000, 8000, &zeros);
    drop(zeros);
    assert!(bomb.len() < 2 << 20, "{} bytes", bomb.len());
    let e = error_line(
        &render_cli(
            &d,
            &doc(&data_url("image/png", &bomb)),
            &["--max-memory", "512MiB"],
        )
        .0,
    );
    assert!(
        e.contains("memory budget") && e.contains("8000 × 8000"),
        "{e}"
    );
    // A GIF whose screen and frame claim 65535 × 65535.
    let mut gif = b"GIF89a\xff\xff\xff\xff\x00\x00\x00".to_vec();
    gif.extend_from_slice(b",\x00\x00\x00\x00\xff\xff\xff\xff\x00\x02\x02\x44\x01\x00;");
    let (r, _) = render_cli(&d, &doc(&data_url("image/gif", &gif)), &[]);
    let e = error_line(&r);
    assert!(e.contains("memory budget"), "{e}");
    // Undecodable data is skipped with a warning, the rest drawn.
    let (r, p) = render_cli(&d, &doc(&data_url("image/png", &png_header(4, 4))), &[]);
    assert!(p.is_some_and(|p| p[3] == 1.0), "stderr {:?}", r.stderr);
    assert!(r.stderr.contains("does not decode"), "{:?}", r.stderr);
    // SVG images instantiated many times by `use` parse their text each time: bounded.
    let big = svg(
        8,
        8,
        &format!(
            "<!--{}--><rect width=\"8\" height=\"8\"/>",
            "x".repeat(1 << 20)
        ),
    );
    let mut body = format!(
        "<defs><image id=\"i\" width=\"8\" height=\"8\" href=\"{}\"/></defs>",
        data_url("image/svg+xml", big.as_bytes())
    );
    for _ in 0..100 {
        body.push_str("<use href=\"#i\"/>");
    }
    let e = error_line(&render_cli(&d, &svg(8, 8, &body), &[]).0);
    assert!(e.contains("SVG images expand"), "{e}");
}
