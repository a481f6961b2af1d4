use prefilter::*;
use std::time::Instant;
fn main() {
    for name in ["tiger", "paper", "material_design_icons"] {
        let p = format!("../shared/fixtures/scenes/{name}.svg");
        let t = Instant::now();
        let doc = prefilter::svg::load(std::path::Path::new(&p)).unwrap();
        let tp = t.elapsed();
        let opts = RenderOptions { width: Some(1024), ..Default::default() };
        let mut e = ExactEngine::new();
        let mut best = f64::MAX; let mut bestts = f64::MAX;
        let mut img = None; let mut ts = None;
        for _ in 0..5 {
            let t = Instant::now();
            img = Some(prefilter::render(&doc.scene, &Method::Exact, &opts).unwrap());
            best = best.min(t.elapsed().as_secs_f64());
            let t = Instant::now();
            ts = Some(prefilter::reference::render_tiny_skia(&doc.scene, &opts).unwrap());
            bestts = bestts.min(t.elapsed().as_secs_f64());
        }
        let img = img.unwrap();
        println!("{name}: parse {:?}, exact {:.1} ms, tiny-skia {:.1} ms, ratio {:.2}, unsupported {:?}", tp, best*1e3, bestts*1e3, best/bestts, doc.unsupported);
        prefilter::output::write(&img, std::path::Path::new(&format!("/tmp/{name}.png")), false).unwrap();
        prefilter::output::write(&ts.unwrap(), std::path::Path::new(&format!("/tmp/{name}_ts.png")), false).unwrap();
    }
}
