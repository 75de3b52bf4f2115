//! Loading scenes (OBJ + MTL + TOML through the pre-scan and tobj) and writing PNG and id maps.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use raster_core::Buffer;

fn bench(c: &mut Criterion) {
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../testkit/data");
    let mut g = c.benchmark_group("io");
    g.sample_size(20);
    for name in ["cornell_box", "spot"] {
        let p = models.join(format!("{name}.toml"));
        g.bench_function(format!("load/{name}"), |b| {
            b.iter(|| black_box(raster_io::load_scene(&p).unwrap()))
        });
    }
    let dir = std::env::temp_dir().join(format!("realism-io-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ids = Buffer::par_from_fn(512, 512, |x, y| x ^ (y << 9));
    let rgb = Buffer::par_from_fn(512, 512, |x, y| [x as f32 / 512.0, y as f32 / 512.0, 0.5]);
    g.bench_function("write_ids_png/512x512", |b| {
        b.iter(|| raster_io::write_ids_png(&dir.join("i.png"), &ids).unwrap())
    });
    g.bench_function("write_png_linear/512x512", |b| {
        b.iter(|| raster_io::write_png_linear(&dir.join("c.png"), &rgb).unwrap())
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
