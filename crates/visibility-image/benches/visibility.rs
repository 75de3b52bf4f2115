//! The z-buffer and ray casting on the bunny and the dragon of ../shared/models at 512x512
//! and 1920x1080 (the embedded Cornell box and Spot when that folder is absent).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use raster_core::{HiddenSurface, Shot};
use visibility_image::{RayCast, ZBuffer};

fn scenes() -> Vec<(String, Shot)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/models");
    let mut v = Vec::new();
    for name in ["bunny", "dragon"] {
        let p = dir.join(format!("{name}.toml"));
        if p.exists() {
            v.push((
                name.to_owned(),
                raster_io::load_scene(&p).expect("shared model loads").shot,
            ));
        }
    }
    if v.is_empty() {
        eprintln!(
            "{} is absent: benchmarking the embedded Cornell box and Spot",
            dir.display()
        );
        v.push(("cornell_box".into(), testkit::scenes::cornell_box(512, 512)));
        v.push((
            "spot".into(),
            testkit::scenes::embedded("spot", 512, 512).expect("embedded"),
        ));
    }
    v
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("visibility");
    g.sample_size(10);
    for (name, mut shot) in scenes() {
        for (w, h) in [(512, 512), (1920, 1080)] {
            shot.width = w;
            shot.height = h;
            let view = shot.view().unwrap();
            let _ = view.bvh(); // built once per view, outside the timed pass
            g.bench_function(format!("zbuffer/{name}/{w}x{h}"), |b| {
                b.iter(|| black_box(ZBuffer::default().render(&view)))
            });
            g.bench_function(format!("raycast/{name}/{w}x{h}"), |b| {
                b.iter(|| black_box(RayCast.render(&view)))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
