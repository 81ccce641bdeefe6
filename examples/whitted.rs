//! Whitted's 1980 scene rendered by the kernel: `cargo run --release --example whitted`
//! writes `whitted.png` (options: `--size WxH`, `--out FILE`).

mod common;

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut size, mut out) = (
        whitted::scenes::WHITTED_1980_SIZE,
        String::from("whitted.png"),
    );
    while let Some(a) = args.next() {
        match a.as_str() {
            "--size" => {
                let v = args.next().expect("--size WxH");
                let (w, h) = v.split_once('x').expect("--size WxH");
                size = (w.parse().expect("width"), h.parse().expect("height"));
            }
            "--out" => out = args.next().expect("--out FILE"),
            _ => panic!("usage: whitted [--size WxH] [--out FILE]"),
        }
    }
    let demo = whitted::scenes::whitted_1980(size.0, size.1);
    let ps = demo.scene.scene().prepare().expect("valid scene");
    println!("features: {:?}", ps.features());
    let r = common::render(&ps, &demo.camera, &demo.options, demo.width, demo.height);
    common::save_png(&out, r.width, r.height, &r.rgb);
    common::report("whitted", &r);
    println!("wrote {out}");
}
