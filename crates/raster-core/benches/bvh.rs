//! BVH build (every preset) and closest-hit queries on a random triangle soup and on a
//! closed sphere, built from raster-core alone.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{DVec3, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use raster_core::{BuildPreset, Camera, Projection, SceneBuilder, View};

fn soup(n: usize) -> raster_core::Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut b = SceneBuilder::new();
    let e = 2.4 / (n as f32).cbrt();
    for _ in 0..n {
        let c = Vec3::new(rng.random(), rng.random(), rng.random());
        let v: Vec<u32> = (0..3)
            .map(|_| {
                b.position(
                    c + Vec3::new(
                        rng.random_range(-e..e),
                        rng.random_range(-e..e),
                        rng.random_range(-e..e),
                    ),
                )
            })
            .collect();
        b.face(&v, 0);
    }
    b.build().unwrap()
}

fn bench(c: &mut Criterion) {
    let camera = Camera::new(
        DVec3::new(0.5, 0.5, 3.0),
        DVec3::splat(0.5),
        DVec3::Y,
        Projection::Perspective { fovy_deg: 40.0 },
        0.5,
        10.0,
    )
    .unwrap();
    let mut g = c.benchmark_group("bvh_build");
    g.sample_size(10);
    for n in [10_000, 100_000] {
        let scene = soup(n);
        let view = View::new(&scene, &camera, 256, 256).unwrap();
        for p in BuildPreset::ALL {
            g.bench_function(format!("soup{n}/{}", p.name()), |b| {
                b.iter(|| black_box(view.build_bvh(p)))
            });
        }
    }
    g.finish();
    let scene = soup(100_000);
    let view = View::new(&scene, &camera, 128, 128).unwrap();
    let bvh = view.build_bvh(BuildPreset::Medium);
    c.bench_function("bvh_closest_hit/soup100000/128x128", |b| {
        b.iter(|| {
            let mut hits = 0u32;
            for y in 0..128 {
                for x in 0..128 {
                    let (o, d) = view.pixel_ray(x, y);
                    hits += u32::from(bvh.closest_hit(o, d, 0.5, 10.0).is_some());
                }
            }
            black_box(hits)
        });
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
