//! The ray tracer per frame: the mirror-and-glass Cornell box at 256x256 (depth 5, one
//! sample, and 4 adaptive samples), and the bunny of ../shared/models at 512x512 (primary
//! and shadow rays) when that folder is present.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use raytrace::{TraceOptions, Tracer};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("raytrace");
    g.sample_size(10);
    let shot = testkit::scenes::cornell_mirror_glass(256, 256);
    let view = shot.view().unwrap();
    for (label, o) in [
        ("depth5-1spp", TraceOptions::default()),
        (
            "depth5-4spp-adaptive",
            TraceOptions {
                spp: 4,
                adaptive: true,
                ..TraceOptions::default()
            },
        ),
    ] {
        let tracer = Tracer::new(&shot.scene, o).unwrap();
        g.bench_function(format!("cornell-mirror-glass/{label}"), |b| {
            b.iter(|| black_box(tracer.render(&view)))
        });
    }
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/models/bunny.toml");
    if p.exists() {
        let mut s = raster_io::load_scene(&p).expect("shared model loads").shot;
        s.width = 512;
        s.height = 512;
        let view = s.view().unwrap();
        let tracer = Tracer::new(&s.scene, TraceOptions::default()).unwrap();
        g.bench_function("bunny/512", |b| b.iter(|| black_box(tracer.render(&view))));
    } else {
        eprintln!("{} is absent: the bunny is not benchmarked", p.display());
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
