//! Flat Lambert shading of a visible set (Cornell box and Spot, 512x512).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use raster_core::HiddenSurface;

fn bench(c: &mut Criterion) {
    for (name, shot) in [
        ("cornell_box", testkit::scenes::cornell_box(512, 512)),
        ("spot", testkit::scenes::embedded("spot", 512, 512).unwrap()),
    ] {
        let view = shot.view().unwrap();
        let vis = visibility_image::ZBuffer::default().render(&view).visible;
        c.bench_function(&format!("flat/{name}/512x512"), |b| {
            b.iter(|| black_box(shading_local::flat(&view, &vis)))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
