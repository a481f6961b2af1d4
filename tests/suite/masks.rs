//! SVG masks: `svg-fixtures/masks.svg` (luminance and alpha, region and content units, a
//! mask on a mask, masks on groups with opacity and on translucent shapes) against resvg
//! and tiny-skia's masks (independent implementations), the scene methods against each
//! other, the luminance of a grey in closed form, and hostile nesting.

use crate::common;

use prefilter::{Image, Scene};

fn parse(text: &str) -> Scene {
    let doc = prefilter::svg::parse(text).unwrap();
    assert!(doc.unsupported.is_empty(), "{:?}", doc.unsupported);
    doc.scene
}

fn render(scene: &Scene, spec: &str) -> Image {
    common::render_method(scene, spec)
}

fn fixture() -> (Scene, String) {
    let text = std::fs::read_to_string(common::project_fixture("masks.svg")).unwrap();
    (parse(&text), text)
}

#[test]
fn mask_fixture_matches_resvg_and_tiny_skia() {
    let (scene, text) = fixture();
    common::assert_like_the_references(&scene, &text);
}

#[test]
fn scene_methods_agree_on_masks() {
    common::assert_scene_methods_agree(&fixture().0);
}

#[test]
fn a_grey_luminance_mask_keeps_its_grey_level() {
    // The weights sum to 1, so a grey v keeps v of an opaque square; black keeps nothing
    // and a mask that draws nowhere hides the square.
    let grey = 0x80 as f32 / 255.0;
    let text = r##"<svg xmlns="http://www.w3.org/2000/svg" width="30" height="10">
      <mask id="g" maskUnits="userSpaceOnUse" x="0" y="0" width="30" height="10">
        <rect width="10" height="10" fill="#808080"/><rect x="10" width="10" height="10" fill="black"/>
      </mask>
      <rect width="30" height="10" fill="blue" mask="url(#g)"/>
    </svg>"##;
    let image = render(&parse(text), "exact");
    let (kept, black, outside) = (image.pixel(5, 5), image.pixel(15, 5), image.pixel(25, 5));
    assert!(
        (kept[3] - grey).abs() < 1e-5 && (kept[2] - grey).abs() < 1e-5,
        "{kept:?}"
    );
    assert_eq!(black, [0.0; 4]);
    assert_eq!(outside, [0.0; 4]);
}

#[test]
fn mask_cycles_and_deep_nesting_are_bounded() {
    // A mask whose content uses the mask itself: the inner use draws nothing.
    let cycle = r##"<svg xmlns="http://www.w3.org/2000/svg" width="20" height="20">
      <mask id="m"><rect width="20" height="20" fill="white" mask="url(#m)"/><rect width="10" height="20" fill="white"/></mask>
      <rect width="20" height="20" fill="blue" mask="url(#m)"/>
    </svg>"##;
    let image = render(&parse(cycle), "exact");
    assert_eq!(image.pixel(5, 5)[3], 1.0);
    assert_eq!(image.pixel(15, 5)[3], 0.0);
    // A chain of 40 masks, each masked by the next: refused with an error naming it.
    let mut defs = String::new();
    for i in 0..40 {
        defs += &format!(
            r##"<mask id="m{i}" mask="url(#m{})"><rect width="20" height="20" fill="white"/></mask>"##,
            i + 1
        );
    }
    let chain = format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="20" height="20">{defs}<rect width="20" height="20" mask="url(#m0)"/></svg>"##
    );
    let err = prefilter::svg::parse(&chain).unwrap_err().to_string();
    assert!(err.contains("masks nested"), "{err}");
}

/// Mask content inherits from the mask element's ancestors, not from the element it masks
/// nor from the initial values: `svg-fixtures/mask-style.svg` puts the content's fill,
/// stroke, `color` and `fill-opacity` on the mask's ancestors, and the opposite on the
/// masked elements' group. With the initial style the content would be black (luminance
/// 0) and hide both shapes.
#[test]
fn mask_content_inherits_from_the_mask_ancestors() {
    let text = std::fs::read_to_string(common::project_fixture("mask-style.svg")).unwrap();
    let scene = parse(&text);
    common::assert_like_the_references(&scene, &text);
    let image = render(&scene, "exact");
    // The circle's fill is white (from `defs`): the navy rectangle is kept whole there.
    let navy = [0.0, 0.0, 128.0 / 255.0, 1.0];
    let centre = image.pixel(50, 50);
    assert!(
        (0..4).all(|c| (centre[c] - navy[c]).abs() < 1e-5),
        "{centre:?}"
    );
    // Its stroke is grey #808080, 12 wide (from `defs`): the navy at its luminance, over
    // the background.
    let grey = 128.0 / 255.0;
    let ring = image.pixel(87, 50);
    let want = grey * 128.0 / 255.0 + (1.0 - grey) * 238.0 / 255.0;
    assert!((ring[2] - want).abs() < 1e-3, "{ring:?} vs {want}");
    // `currentColor` is white and `fill-opacity` ½ (from the mask's group): half the dark
    // red over the background.
    let square = image.pixel(155, 50);
    let want = 0.5 * 139.0 / 255.0 + 0.5 * 238.0 / 255.0;
    assert!((square[0] - want).abs() < 1e-3, "{square:?} vs {want}");
}
