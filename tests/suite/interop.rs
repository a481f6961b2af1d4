//! Interop for UI code: drawing into tiny-skia pixmaps through [`FillExact`], the
//! conversions from tiny-skia's path and stroke, and kurbo's `BezPath` both ways.

use glam::{DAffine2, DVec2};
use kurbo::{BezPath, Shape};
use prefilter::pixmap::{FillExact, Pixmap, PixmapMut, Rasterizer, Unsupported};
use prefilter::{Color, FillRule, LineCap, LineJoin, Path, PathEl, StrokeStyle};
use tiny_skia as sk;

/// Pairs of the same path: tiny-skia's (f32) and ours (the same numbers in f64).
struct Both {
    sk: sk::PathBuilder,
    ours: Path,
}

impl Both {
    fn new() -> Self {
        Both {
            sk: sk::PathBuilder::new(),
            ours: Path::new(),
        }
    }
    fn m(mut self, x: f32, y: f32) -> Self {
        self.sk.move_to(x, y);
        self.ours.move_to(x as f64, y as f64);
        self
    }
    fn l(mut self, x: f32, y: f32) -> Self {
        self.sk.line_to(x, y);
        self.ours.line_to(x as f64, y as f64);
        self
    }
    fn q(mut self, cx: f32, cy: f32, x: f32, y: f32) -> Self {
        self.sk.quad_to(cx, cy, x, y);
        self.ours.quad_to(cx as f64, cy as f64, x as f64, y as f64);
        self
    }
    fn c(mut self, c: [f32; 6]) -> Self {
        self.sk.cubic_to(c[0], c[1], c[2], c[3], c[4], c[5]);
        let c = c.map(|v| v as f64);
        self.ours.cubic_to(c[0], c[1], c[2], c[3], c[4], c[5]);
        self
    }
    fn z(mut self) -> Self {
        self.sk.close();
        self.ours.close();
        self
    }
    fn done(self) -> (sk::Path, Path) {
        (self.sk.finish().unwrap(), self.ours)
    }
}

/// A few paths: a triangle, a curved blob of quads and cubics, a self-intersecting star
/// (where the fill rules differ), and two subpaths.
fn paths() -> Vec<(sk::Path, Path)> {
    vec![
        Both::new()
            .m(3.3, 2.1)
            .l(40.7, 9.9)
            .l(12.25, 44.6)
            .z()
            .done(),
        Both::new()
            .m(5.0, 24.0)
            .q(20.0, -4.0, 40.0, 20.0)
            .c([45.0, 30.0, 30.0, 50.0, 20.0, 44.0])
            .c([12.0, 40.0, 1.0, 38.0, 5.0, 24.0])
            .z()
            .done(),
        Both::new()
            .m(24.0, 2.0)
            .l(37.0, 44.0)
            .l(2.5, 17.0)
            .l(45.5, 17.0)
            .l(11.0, 44.0)
            .z()
            .done(),
        Both::new()
            .m(2.0, 2.0)
            .l(20.0, 2.0)
            .l(20.0, 20.0)
            .z()
            .m(30.5, 30.5)
            .l(46.0, 31.0)
            .l(33.0, 47.0)
            .done(),
    ]
}

fn transforms() -> Vec<sk::Transform> {
    vec![
        sk::Transform::identity(),
        sk::Transform::from_translate(0.375, -1.25),
        sk::Transform::from_row(0.8, 0.3, -0.25, 0.9, 6.0, 2.5),
    ]
}

fn affine(t: sk::Transform) -> DAffine2 {
    DAffine2::from_cols_array(&[t.sx, t.ky, t.kx, t.sy, t.tx, t.ty].map(|v| v as f64))
}

fn paint(c: sk::Color) -> sk::Paint<'static> {
    let mut p = sk::Paint::default();
    p.set_color(c);
    p
}

fn color(c: sk::Color) -> Color {
    Color {
        r: c.red(),
        g: c.green(),
        b: c.blue(),
        a: c.alpha(),
    }
}

const W: u32 = 48;

/// A tiny-skia pixmap and one of ours with the same non-empty background (so blending is
/// tested, not only coverage).
fn backgrounds() -> (sk::Pixmap, Pixmap) {
    let mut skp = sk::Pixmap::new(W, W).unwrap();
    let mut ours = Pixmap::new(W, W).unwrap();
    let mut r = Rasterizer::new();
    let bg = Path::rect(0.0, 0.0, 30.0, 48.0);
    let c = Color {
        r: 0.2,
        g: 0.6,
        b: 0.9,
        a: 0.7,
    };
    let rule = FillRule::NonZero;
    r.fill_path(&mut ours.as_mut(), &bg, c, rule, DAffine2::IDENTITY);
    let mut view = PixmapMut::try_from(&mut skp).unwrap();
    r.fill_path(&mut view, &bg, c, rule, DAffine2::IDENTITY);
    assert_eq!(skp.data(), ours.data());
    (skp, ours)
}

#[test]
fn fill_into_tiny_skia_gives_the_bytes_of_our_own_pixmap() {
    let colors = [
        sk::Color::BLACK,
        sk::Color::from_rgba(0.9, 0.25, 0.1, 0.6).unwrap(),
    ];
    let mut drawn = 0;
    for (i, (skpath, ours)) in paths().into_iter().enumerate() {
        for t in transforms() {
            for (sk_rule, rule) in [
                (sk::FillRule::Winding, FillRule::NonZero),
                (sk::FillRule::EvenOdd, FillRule::EvenOdd),
            ] {
                for c in colors {
                    let (mut skp, mut mine) = backgrounds();
                    skp.fill_path_exact(&skpath, &paint(c), sk_rule, t, None)
                        .unwrap();
                    let mut r = Rasterizer::new();
                    r.fill_path(&mut mine.as_mut(), &ours, color(c), rule, affine(t));
                    assert_eq!(skp.data(), mine.data(), "path {i}, {t:?}, {rule:?}");
                    let background = backgrounds().1;
                    drawn += usize::from(mine.data() != background.data());
                }
            }
        }
    }
    assert_eq!(drawn, 4 * 3 * 2 * 2, "every call drew something");
}

/// The length of `[a, b] ∩ [x, x + 1]`.
fn overlap(a: f64, b: f64, x: f64) -> f64 {
    (b.min(x + 1.0) - a.max(x)).max(0.0)
}

#[test]
fn fractional_rectangle_bytes_are_255_times_the_area_rounded() {
    // Edges chosen so that no pixel's 255·area lies near a half.
    let (x0, x1, y0, y1) = (1.35f32, 9.85f32, 2.6f32, 7.15f32);
    let rect = sk::Rect::from_ltrb(x0, y0, x1, y1).unwrap();
    let path = sk::PathBuilder::from_rect(rect);
    let orange = sk::Color::from_rgba(1.0, 0.4, 0.0, 1.0).unwrap();
    for (t, (dx, dy)) in [
        (sk::Transform::identity(), (0.0, 0.0)),
        (sk::Transform::from_translate(20.0, 30.0), (20.0, 30.0)),
    ] {
        let mut skp = sk::Pixmap::new(W, W).unwrap();
        skp.fill_path_exact(&path, &paint(orange), sk::FillRule::Winding, t, None)
            .unwrap();
        let (x0, x1) = (x0 as f64 + dx, x1 as f64 + dx);
        let (y0, y1) = (y0 as f64 + dy, y1 as f64 + dy);
        for y in 0..W {
            for x in 0..W {
                let area = overlap(x0, x1, x as f64) * overlap(y0, y1, y as f64);
                let byte = |v: f64| {
                    let b = 255.0 * v;
                    assert!((b - b.floor() - 0.5).abs() > 1e-3, "a half at {x},{y}");
                    b.round() as u8
                };
                let want = [byte(area), byte(0.4 * area), 0, byte(area)];
                let px = skp.pixel(x, y).unwrap();
                let got = [px.red(), px.green(), px.blue(), px.alpha()];
                assert_eq!(got, want, "pixel {x},{y} (area {area})");
            }
        }
    }
}

/// tiny-skia's stroke and our style for the same pen.
fn pens() -> Vec<(sk::Stroke, StrokeStyle)> {
    let mut out = Vec::new();
    let caps = [
        (sk::LineCap::Butt, LineCap::Butt),
        (sk::LineCap::Round, LineCap::Round),
        (sk::LineCap::Square, LineCap::Square),
    ];
    let joins = [
        (sk::LineJoin::Miter, LineJoin::Miter),
        (sk::LineJoin::Round, LineJoin::Round),
        (sk::LineJoin::Bevel, LineJoin::Bevel),
    ];
    let dashes: [(&[f32], f32); 3] = [(&[], 0.0), (&[4.0, 2.5], 1.5), (&[6.0, 1.0, 0.5, 3.0], 0.0)];
    for (i, (skc, cap)) in caps.into_iter().enumerate() {
        for (j, (skj, join)) in joins.into_iter().enumerate() {
            let (array, offset) = dashes[(i + j) % 3];
            let (width, miter) = ([3.5f32, 1.25, 6.0][j], [4.0f32, 1.5, 10.0][i]);
            let sk_stroke = sk::Stroke {
                width,
                miter_limit: miter,
                line_cap: skc,
                line_join: skj,
                dash: (!array.is_empty())
                    .then(|| sk::StrokeDash::new(array.to_vec(), offset).unwrap()),
            };
            let style = StrokeStyle {
                width: width as f64,
                cap,
                join,
                miter_limit: miter as f64,
                dashes: array.iter().map(|&v| v as f64).collect::<Vec<_>>().into(),
                dash_offset: if array.is_empty() { 0.0 } else { offset as f64 },
            };
            out.push((sk_stroke, style));
        }
    }
    out
}

#[test]
fn strokes_through_tiny_skia_stroke_match_our_own_stroke() {
    let black = paint(sk::Color::BLACK);
    for (k, (skpath, ours)) in paths().into_iter().enumerate() {
        for (sk_stroke, style) in pens() {
            assert_eq!(StrokeStyle::try_from(&sk_stroke).unwrap(), style);
            for t in transforms() {
                let (mut skp, mut mine) = backgrounds();
                skp.stroke_path_exact(&skpath, &black, &sk_stroke, t, None)
                    .unwrap();
                let mut r = Rasterizer::new();
                r.stroke_path(&mut mine.as_mut(), &ours, Color::BLACK, &style, affine(t));
                assert_eq!(skp.data(), mine.data(), "path {k}, {style:?}, {t:?}");
                assert_ne!(
                    mine.data(),
                    backgrounds().1.data(),
                    "path {k}: nothing drawn"
                );
            }
        }
    }
}

#[test]
fn a_stroked_circle_is_drawn_through_the_same_route() {
    // A circle path under a similarity is the stroked-circle primitive for both calls.
    let circle = sk::PathBuilder::from_circle(24.0, 24.0, 15.5).unwrap();
    let ours = Path::from(&circle);
    let stroke = sk::Stroke {
        width: 4.5,
        ..sk::Stroke::default()
    };
    let t = sk::Transform::from_row(0.9, 0.2, -0.2, 0.9, 3.0, 1.0);
    let mut skp = sk::Pixmap::new(W, W).unwrap();
    skp.stroke_path_exact(&circle, &paint(sk::Color::BLACK), &stroke, t, None)
        .unwrap();
    let mut mine = Pixmap::new(W, W).unwrap();
    let style = StrokeStyle::try_from(&stroke).unwrap();
    Rasterizer::new().stroke_path(&mut mine.as_mut(), &ours, Color::BLACK, &style, affine(t));
    assert_eq!(skp.data(), mine.data());
}

#[test]
fn tiny_skia_and_exact_agree_inside_a_large_rectangle() {
    let (w, h) = (300u32, 200u32);
    let rect = sk::Rect::from_ltrb(10.3, 12.6, 287.8, 190.2).unwrap();
    let path = sk::PathBuilder::from_rect(rect);
    let c = sk::Color::from_rgba(0.3, 0.7, 0.2, 0.8).unwrap();
    let mut theirs = sk::Pixmap::new(w, h).unwrap();
    let mut ours = sk::Pixmap::new(w, h).unwrap();
    for p in [&mut theirs, &mut ours] {
        p.fill(sk::Color::from_rgba(0.9, 0.1, 0.4, 0.5).unwrap());
    }
    let id = sk::Transform::identity();
    theirs.fill_path(&path, &paint(c), sk::FillRule::Winding, id, None);
    ours.fill_path_exact(&path, &paint(c), sk::FillRule::Winding, id, None)
        .unwrap();
    let (mut sum_t, mut sum_o) = (0.0, 0.0);
    for y in 0..h {
        for x in 0..w {
            let (a, b) = (theirs.pixel(x, y).unwrap(), ours.pixel(x, y).unwrap());
            let (a, b) = (
                [a.red(), a.green(), a.blue(), a.alpha()],
                [b.red(), b.green(), b.blue(), b.alpha()],
            );
            let inside = (12..287).contains(&x) && (14..189).contains(&y);
            if inside {
                for i in 0..4 {
                    assert!(a[i].abs_diff(b[i]) <= 1, "pixel {x},{y}: {a:?} vs {b:?}");
                }
            }
            sum_t += a[3] as f64;
            sum_o += b[3] as f64;
        }
    }
    // Edges included, the total alpha agrees to well under a percent.
    assert!((sum_t - sum_o).abs() < 1e-3 * sum_o, "{sum_t} vs {sum_o}");
}

#[test]
fn a_mask_scales_the_coverage() {
    let path = sk::PathBuilder::from_rect(sk::Rect::from_ltrb(0.0, 0.0, 16.0, 16.0).unwrap());
    let mut mask = sk::Mask::new(16, 16).unwrap();
    for (i, m) in mask.data_mut().iter_mut().enumerate() {
        *m = (i % 16 * 17) as u8;
    }
    let mut p = sk::Pixmap::new(16, 16).unwrap();
    let black = paint(sk::Color::BLACK);
    let id = sk::Transform::identity();
    p.fill_path_exact(&path, &black, sk::FillRule::Winding, id, Some(&mask))
        .unwrap();
    for x in 0..16 {
        assert_eq!(p.pixel(x, 7).unwrap().alpha(), (x * 17) as u8);
    }
    // A mask of another size is refused, and nothing is drawn.
    let small = sk::Mask::new(8, 16).unwrap();
    let mut q = sk::Pixmap::new(16, 16).unwrap();
    let r = q.fill_path_exact(&path, &black, sk::FillRule::Winding, id, Some(&small));
    assert_eq!(r, Err(Unsupported::Mask));
    assert!(q.data().iter().all(|&b| b == 0));
}

#[test]
fn what_is_not_drawn_exactly_is_refused_and_leaves_the_pixels() {
    let path = sk::PathBuilder::from_rect(sk::Rect::from_ltrb(2.0, 2.0, 12.0, 12.0).unwrap());
    let id = sk::Transform::identity();
    let rule = sk::FillRule::Winding;
    let mut p = sk::Pixmap::new(16, 16).unwrap();
    let gradient = sk::LinearGradient::new(
        sk::Point::from_xy(0.0, 0.0),
        sk::Point::from_xy(16.0, 0.0),
        vec![
            sk::GradientStop::new(0.0, sk::Color::BLACK),
            sk::GradientStop::new(1.0, sk::Color::WHITE),
        ],
        sk::SpreadMode::Pad,
        id,
    )
    .unwrap();
    let shaded = sk::Paint {
        shader: gradient,
        ..sk::Paint::default()
    };
    assert_eq!(
        p.fill_path_exact(&path, &shaded, rule, id, None),
        Err(Unsupported::Shader)
    );
    let mut multiply = paint(sk::Color::BLACK);
    multiply.blend_mode = sk::BlendMode::Multiply;
    assert_eq!(
        p.fill_path_exact(&path, &multiply, rule, id, None),
        Err(Unsupported::BlendMode(sk::BlendMode::Multiply))
    );
    let mut gamma = paint(sk::Color::BLACK);
    gamma.colorspace = sk::ColorSpace::FullSRGBGamma;
    assert_eq!(
        p.fill_path_exact(&path, &gamma, rule, id, None),
        Err(Unsupported::ColorSpace(sk::ColorSpace::FullSRGBGamma))
    );
    let clip = sk::Stroke {
        line_join: sk::LineJoin::MiterClip,
        ..sk::Stroke::default()
    };
    let black = paint(sk::Color::BLACK);
    assert_eq!(
        p.stroke_path_exact(&path, &black, &clip, id, None),
        Err(Unsupported::LineJoin)
    );
    let dashed_hairline = sk::Stroke {
        width: 0.0,
        dash: sk::StrokeDash::new(vec![2.0, 2.0], 0.0),
        ..sk::Stroke::default()
    };
    assert_eq!(
        p.stroke_path_exact(&path, &black, &dashed_hairline, id, None),
        Err(Unsupported::Dash)
    );
    // Drawn as tiny-skia does: nothing, without an error.
    let negative = sk::Stroke {
        width: -1.0,
        ..sk::Stroke::default()
    };
    assert_eq!(
        p.stroke_path_exact(&path, &black, &negative, id, None),
        Ok(())
    );
    let flat = sk::Transform::from_scale(0.0, 1.0);
    assert_eq!(p.fill_path_exact(&path, &black, rule, flat, None), Ok(()));
    assert!(p.data().iter().all(|&b| b == 0));
    // The refusals say what they refuse.
    assert!(Unsupported::Shader.to_string().contains("solid"));
}

#[test]
fn a_hairline_is_one_device_pixel_wide() {
    let mut pb = sk::PathBuilder::new();
    pb.move_to(1.0, 2.75);
    pb.line_to(6.0, 2.75);
    let line = pb.finish().unwrap();
    let hairline = sk::Stroke {
        width: 0.0,
        ..sk::Stroke::default()
    };
    // Scaled by 2: the line runs along y = 5.5 from x = 2 to 12, still 1 px wide.
    let mut p = sk::Pixmap::new(16, 16).unwrap();
    let t = sk::Transform::from_scale(2.0, 2.0);
    p.stroke_path_exact(&line, &paint(sk::Color::BLACK), &hairline, t, None)
        .unwrap();
    for y in 0..16 {
        for x in 0..16 {
            let want = if y == 5 && (2..12).contains(&x) {
                255
            } else {
                0
            };
            assert_eq!(p.pixel(x, y).unwrap().alpha(), want, "pixel {x},{y}");
        }
    }
}

#[test]
fn a_tiny_skia_pixmap_is_drawn_in_place() {
    let mut skp = sk::Pixmap::new(8, 8).unwrap();
    let before = skp.data().as_ptr();
    {
        let mut view = PixmapMut::try_from(&mut skp).unwrap();
        let square = Path::rect(0.0, 0.0, 4.0, 4.0);
        let rule = FillRule::NonZero;
        Rasterizer::new().fill_path(&mut view, &square, Color::BLACK, rule, DAffine2::IDENTITY);
    }
    assert_eq!(skp.data().as_ptr(), before);
    assert_eq!(skp.pixel(1, 1).unwrap().alpha(), 255);
    assert_eq!(skp.pixel(5, 5).unwrap().alpha(), 0);
    // Through tiny-skia's borrowed view too.
    let mut m = skp.as_mut();
    let mut view = PixmapMut::try_from(&mut m).unwrap();
    let square = Path::rect(6.0, 6.0, 2.0, 2.0);
    let rule = FillRule::NonZero;
    Rasterizer::new().fill_path(&mut view, &square, Color::BLACK, rule, DAffine2::IDENTITY);
    assert_eq!(skp.pixel(7, 7).unwrap().alpha(), 255);
}

#[test]
fn tiny_skia_paths_convert_segment_for_segment() {
    let (skpath, ours) = paths().swap_remove(1);
    assert_eq!(Path::from(&skpath), ours);
    let (skpath, ours) = paths().swap_remove(3);
    assert_eq!(Path::from(skpath), ours);
    assert_eq!(
        prefilter::FillRule::from(sk::FillRule::EvenOdd),
        FillRule::EvenOdd
    );
    // A dash offset is read back as tiny-skia keeps it: reduced into one period.
    let stroke = sk::Stroke {
        dash: sk::StrokeDash::new(vec![3.0, 1.0], -1.0),
        ..sk::Stroke::default()
    };
    let style = StrokeStyle::try_from(&stroke).unwrap();
    assert_eq!(
        (&style.dashes[..], style.dash_offset),
        (&[3.0, 1.0][..], 3.0)
    );
}

#[test]
fn bez_paths_round_trip_both_ways() {
    let mut bez = BezPath::new();
    bez.move_to((1.0, 2.0));
    bez.line_to((3.5, -4.25));
    bez.quad_to((5.0, 6.0), (7.0, 8.0));
    bez.curve_to((9.0, 10.0), (11.0, 12.0), (1e-300, 1e300));
    bez.close_path();
    bez.move_to((20.0, 20.0));
    bez.line_to((0.1, 0.2));
    let path = Path::from(&bez);
    assert_eq!(path.elements().len(), bez.elements().len());
    assert_eq!(path.elements()[5], PathEl::MoveTo(DVec2::new(20.0, 20.0)));
    assert_eq!(BezPath::from(&path), bez);
    assert_eq!(BezPath::from(Path::from(bez.clone())), bez);
    // A kurbo shape as it comes, drawn like our own circle of the same elements.
    let circle = kurbo::Circle::new((8.0, 8.0), 5.0).to_path(1e-9);
    let ours = Path::from(circle.clone());
    assert_eq!(BezPath::from(ours.clone()), circle);
    let mut a = Pixmap::new(16, 16).unwrap();
    Rasterizer::new().fill_path(
        &mut a.as_mut(),
        &ours,
        Color::BLACK,
        FillRule::NonZero,
        DAffine2::IDENTITY,
    );
    let total: f64 = a.data().chunks(4).map(|p| p[3] as f64 / 255.0).sum();
    let disc = std::f64::consts::PI * 25.0;
    assert!((total - disc).abs() < 0.5, "{total} vs {disc}");
}
