//! The error metrics against values computed by hand.

use prefilter::metrics::{
    compare, compare_coverage, compare_linear, compare_masked, edge_pixels, psnr_of_mse,
    signed_area_error, to_linear_premultiplied, Errors,
};
use prefilter::Image;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

#[test]
fn coverage_metrics_by_hand() {
    let render = [0.0, 0.5, 1.0, 0.25];
    let truth = [0.0, 0.25, 1.0, 0.75];
    let e = compare(&render, &truth);
    // |Δ| = 0, 0.25, 0, 0.5.
    assert_eq!(e.max_abs, 0.5);
    // Edge values (0 < t < 1): t = 0.25 and 0.75, errors 0.25 and 0.5.
    assert!(close(e.mean_abs_edge, 0.375), "{e:?}");
    // MSE = (0.0625 + 0.25) / 4 = 0.078125.
    assert!(close(e.rms, 0.078125f64.sqrt()), "{e:?}");
    assert!(close(e.psnr, -10.0 * 0.078125f64.log10()), "{e:?}");
    assert!((e.psnr - 11.072_099_696_478_683).abs() < 1e-9, "{e:?}");
    // Σ render = 1.75, Σ truth = 2: 0.25 too little, relative 0.125.
    assert!(close(e.rel_area, 0.125), "{e:?}");
    assert!(close(signed_area_error(&render, &truth), -0.125));
    assert!(close(signed_area_error(&truth, &render), 0.25 / 1.75));
}

#[test]
fn identical_inputs_have_no_error_and_infinite_psnr() {
    let v = [0.0, 0.3, 1.0, 0.7, 0.0];
    let e = compare(&v, &v);
    assert_eq!(
        e,
        Errors {
            max_abs: 0.0,
            mean_abs_edge: 0.0,
            rms: 0.0,
            psnr: f64::INFINITY,
            rel_area: 0.0,
        }
    );
    assert_eq!(psnr_of_mse(0.0), f64::INFINITY);
    assert!(close(psnr_of_mse(0.01), 20.0));
    assert!(close(psnr_of_mse(1.0), 0.0));
}

#[test]
fn area_error_sign_and_degenerate_truths() {
    // Too much area: positive; too little: negative; the metric is its magnitude.
    assert!(close(signed_area_error(&[1.0, 0.5], &[1.0, 0.25]), 0.2));
    assert!(close(signed_area_error(&[1.0, 0.0], &[1.0, 0.25]), -0.2));
    assert!(close(compare(&[1.0, 0.0], &[1.0, 0.25]).rel_area, 0.2));
    // Equal sums with errors that cancel: no area error, but the other metrics see them.
    let e = compare(&[0.2, 0.8], &[0.4, 0.6]);
    assert_eq!(e.rel_area, 0.0);
    assert!(close(e.max_abs, 0.2) && close(e.mean_abs_edge, 0.2));
    // Empty truth: 0 if the render is empty too, else infinite.
    assert_eq!(signed_area_error(&[0.0, 0.0], &[0.0, 0.0]), 0.0);
    assert_eq!(signed_area_error(&[0.1, 0.0], &[0.0, 0.0]), f64::INFINITY);
}

#[test]
fn no_edge_values_means_zero_edge_mean() {
    let e = compare(&[0.5, 0.0, 1.0], &[1.0, 0.0, 1.0]);
    assert_eq!(e.mean_abs_edge, 0.0);
    assert_eq!(e.max_abs, 0.5);
    // An explicit mask.
    let e = compare_masked(&[0.5, 0.0, 0.9], &[1.0, 0.0, 1.0], &[true, false, true]);
    assert!(close(e.mean_abs_edge, 0.3), "{e:?}");
}

#[test]
fn nan_is_not_hidden() {
    let e = compare(&[f64::NAN, 0.0], &[0.5, 0.0]);
    assert!(e.max_abs.is_nan() && e.rms.is_nan() && e.mean_abs_edge.is_nan());
    let e = compare(&[0.0, f64::NAN], &[0.5, 0.0]);
    assert!(e.max_abs.is_nan());
}

#[test]
#[should_panic(expected = "differ in size")]
fn sizes_must_match() {
    compare(&[0.0, 1.0], &[0.0]);
}

fn image(width: u32, height: u32, data: Vec<[f32; 4]>) -> Image {
    Image {
        width,
        height,
        data,
    }
}

/// The sRGB decoding of IEC 61966-2-1, written out here.
fn decode(v: f64) -> f64 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

#[test]
fn linear_light_unpremultiplies_decodes_and_premultiplies() {
    // Grey 0.5 (sRGB) at alpha 0.5, premultiplied: 0.25.
    let p = to_linear_premultiplied([0.25, 0.25, 0.25, 0.5]);
    let want = decode(0.5) * 0.5;
    assert!((want - 0.107_020_57).abs() < 1e-8);
    for c in &p[..3] {
        assert!((c - want).abs() < 1e-6, "{p:?}");
    }
    assert_eq!(p[3], 0.5);
    assert_eq!(to_linear_premultiplied([0.0; 4]), [0.0; 4]);
    assert_eq!(to_linear_premultiplied([1.0; 4]), [1.0; 4]);
}

#[test]
fn image_metrics_by_hand() {
    // Truth: two opaque black pixels. Render: the first is opaque sRGB grey 0.5.
    let truth = image(2, 1, vec![[0.0, 0.0, 0.0, 1.0]; 2]);
    let render = image(2, 1, vec![[0.5, 0.5, 0.5, 1.0], [0.0, 0.0, 0.0, 1.0]]);
    let g = decode(0.5);
    let e = compare_linear(&render, &truth);
    assert!((e.max_abs - g).abs() < 1e-6, "{e:?}");
    assert!((e.rms - (3.0 * g * g / 8.0).sqrt()).abs() < 1e-6, "{e:?}");
    // The truth is uniform and opaque: no edge pixels.
    assert_eq!(e.mean_abs_edge, 0.0);
    // Σ render − Σ truth = 3g over Σ truth = 2 (the alphas).
    assert!((e.rel_area - 1.5 * g).abs() < 1e-6, "{e:?}");
    // Coverage: the alphas agree.
    let c = compare_coverage(&render, &truth);
    assert_eq!(c.max_abs, 0.0);
    assert_eq!(c.psnr, f64::INFINITY);

    // An edge: truth alpha ½ in the first pixel. Coverage error 0.25 there.
    let truth = image(2, 1, vec![[0.0, 0.0, 0.0, 0.5], [0.0, 0.0, 0.0, 1.0]]);
    let render = image(2, 1, vec![[0.0, 0.0, 0.0, 0.75], [0.0, 0.0, 0.0, 1.0]]);
    let c = compare_coverage(&render, &truth);
    assert!(
        close(c.max_abs, 0.25) && close(c.mean_abs_edge, 0.25),
        "{c:?}"
    );
    assert!(close(c.rel_area, 0.25 / 1.5), "{c:?}");
    // In colour, both pixels are edge pixels (they differ from each other): the mean over
    // their 8 channel values is 0.25 / 8.
    let e = compare_linear(&render, &truth);
    assert!(close(e.mean_abs_edge, 0.25 / 8.0), "{e:?}");
}

#[test]
fn edge_pixels_are_where_the_truth_changes() {
    let flat = image(3, 3, vec![[0.2, 0.1, 0.0, 1.0]; 9]);
    assert!(edge_pixels(&flat).iter().all(|&e| !e));
    let mut dot = flat.clone();
    dot.data[4] = [0.0, 0.0, 0.0, 1.0];
    assert!(edge_pixels(&dot).iter().all(|&e| e));
    let mut corner = image(4, 4, vec![[0.0; 4]; 16]);
    corner.data[0] = [0.0, 0.0, 0.0, 1.0];
    let e = edge_pixels(&corner);
    let marked: Vec<usize> = (0..16).filter(|&i| e[i]).collect();
    assert_eq!(marked, vec![0, 1, 4, 5]);
    let half = image(2, 2, vec![[0.0, 0.0, 0.0, 0.5]; 4]);
    assert!(edge_pixels(&half).iter().all(|&e| e));
}
