use prefilter::*;
fn main() {
    let name = std::env::args().nth(1).unwrap_or("tiger".into());
    let n: usize = std::env::args().nth(2).map(|s| s.parse().unwrap()).unwrap_or(40);
    let p = format!("../shared/fixtures/scenes/{name}.svg");
    let doc = prefilter::svg::load(std::path::Path::new(&p)).unwrap();
    let opts = RenderOptions { width: Some(1024), ..Default::default() };
    let mut e = ExactEngine::new();
    for _ in 0..n { std::hint::black_box(prefilter::render(&doc.scene, &Method::Exact, &opts).unwrap()); }
}
