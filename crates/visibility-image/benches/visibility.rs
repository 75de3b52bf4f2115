//! Every image-space method on the bunny and the dragon of ../shared/models at 512x512 and
//! 1920x1080 (the embedded Cornell box and Spot when that folder is absent); Weiler-Atherton
//! on the bunny at 512x512 only; the saved background z-buffer over 10 frames of Spot round
//! the Cornell box.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use raster_core::{HiddenSurface, Shot};
use visibility_image::{
    OBuffer, RayCast, SavedBackground, Scanline, ScanlineZBuffer, Warnock, WeilerAtherton, ZBuffer,
};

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
            g.bench_function(format!("scanline-zbuffer/{name}/{w}x{h}"), |b| {
                b.iter(|| {
                    // The streaming use: each band handed out and dropped, never assembled.
                    black_box(
                        ScanlineZBuffer::default()
                            .render_bands(&view, |_, band| {
                                black_box(band);
                                Ok::<(), ()>(())
                            })
                            .ok(),
                    )
                })
            });
            g.bench_function(format!("raycast/{name}/{w}x{h}"), |b| {
                b.iter(|| black_box(RayCast.render(&view)))
            });
            g.bench_function(format!("scanline/{name}/{w}x{h}"), |b| {
                b.iter(|| black_box(Scanline.render(&view)))
            });
            g.bench_function(format!("warnock/{name}/{w}x{h}"), |b| {
                b.iter(|| black_box(Warnock::default().render(&view)))
            });
            g.bench_function(format!("obuffer/{name}/{w}x{h}"), |b| {
                b.iter(|| black_box(OBuffer.render(&view)))
            });
            if shot.scene.triangles().len() < 100_000 && w == 512 {
                g.bench_function(format!("weiler-atherton/{name}/{w}x{h}"), |b| {
                    b.iter(|| black_box(WeilerAtherton.render(&view)))
                });
            }
        }
    }
    g.finish();
    let mut g = c.benchmark_group("saved_background");
    g.sample_size(10);
    let shots: Vec<Shot> = (0..10)
        .map(|k| testkit::scenes::spot_in_cornell_box(f64::from(k) / 10.0, 512, 512))
        .collect();
    let views: Vec<_> = shots.iter().map(|s| s.view().unwrap()).collect();
    let saved = SavedBackground::new(&views[0], &testkit::scenes::cornell_box_objects());
    g.bench_function("full/10_frames/512x512", |b| {
        b.iter(|| {
            for v in &views {
                black_box(ZBuffer::default().render(v));
            }
        })
    });
    g.bench_function("saved/10_frames/512x512", |b| {
        b.iter(|| {
            for v in &views {
                black_box(saved.frame(v).unwrap());
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
