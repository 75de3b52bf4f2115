//! The shading pass: flat, Gouraud and Phong shading (incremental and closed-form screen
//! interpolation) of a z-buffer visible set (Cornell box,
//! Spot and, when ../shared/models is present, the bunny at 1920x1080 with its two lights).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use raster_core::HiddenSurface;
use shading_local::{Interpolation, ShadeOptions, Shader, Shading};

fn bench(c: &mut Criterion) {
    let mut shots = vec![
        ("cornell_box", testkit::scenes::cornell_box(512, 512)),
        ("spot", testkit::scenes::embedded("spot", 512, 512).unwrap()),
    ];
    let bunny =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/models/bunny.toml");
    if let Ok(l) = raster_io::load_scene(&bunny) {
        let mut s = l.shot;
        s.width = 1920;
        s.height = 1080;
        shots.push(("bunny", s));
    }
    let mut g = c.benchmark_group("shading");
    g.sample_size(20);
    for (name, shot) in &shots {
        let view = shot.view().unwrap();
        let vis = visibility_image::ZBuffer::default().render(&view).visible;
        g.bench_function(
            format!("zbuffer/{name}/{}x{}", shot.width, shot.height),
            |b| b.iter(|| black_box(visibility_image::ZBuffer::default().render(&view))),
        );
        for (shading, interpolation, label) in [
            (Shading::Flat, Interpolation::Screen, "flat"),
            (Shading::Gouraud, Interpolation::Screen, "gouraud"),
            (
                Shading::Gouraud,
                Interpolation::ScreenClosed,
                "gouraud-closed",
            ),
            (Shading::Phong, Interpolation::Screen, "phong"),
            (Shading::Phong, Interpolation::ScreenClosed, "phong-closed"),
        ] {
            let shader = Shader::new(
                &shot.scene,
                ShadeOptions {
                    shading,
                    interpolation,
                    ..ShadeOptions::default()
                },
            )
            .unwrap();
            g.bench_function(
                format!("{label}/{name}/{}x{}", shot.width, shot.height),
                |b| b.iter(|| black_box(shader.shade(&view, &vis))),
            );
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
