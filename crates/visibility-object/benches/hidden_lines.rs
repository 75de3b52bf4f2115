//! Roberts and Appel per view at 512x512 on the models (the platonic solids and the
//! chamfered cube, embedded; fandisk, rocker arm, bunny_res3 and beetle from
//! ../shared/models when present), every edge and feature edges, on one thread as the
//! OpenCASCADE comparison is (`cargo xtask bench lines` tabulates it); back-face removal on
//! the chamfered cube.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use raster_core::{EdgeSelection, HiddenLine, HiddenSurface, Shot};
use visibility_object::{Appel, ConvexBackface, Roberts};

fn scenes() -> Vec<(String, Shot)> {
    let mut v: Vec<(String, Shot)> = ["platonic_solids", "chamfer_cube"]
        .iter()
        .map(|n| {
            let s = testkit::scenes::embedded(n, 512, 512).expect("embedded");
            ((*n).to_owned(), s)
        })
        .collect();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/models");
    for n in ["fandisk", "rocker_arm", "bunny_res3", "beetle"] {
        let p = dir.join(format!("{n}.toml"));
        if !p.exists() {
            eprintln!("{} is absent: not benchmarked", p.display());
            continue;
        }
        let mut s = raster_io::load_scene(&p).expect("shared model loads").shot;
        s.width = 512;
        s.height = 512;
        v.push((n.to_owned(), s));
    }
    v
}

fn bench(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let mut g = c.benchmark_group("hidden_lines");
    g.sample_size(10);
    for (name, shot) in scenes() {
        let view = shot.view().unwrap();
        let feature = EdgeSelection::Feature { crease_deg: 30.0 };
        let methods: Vec<(&str, Box<dyn HiddenLine>)> = vec![
            (
                "roberts/all",
                Box::new(Roberts {
                    edges: EdgeSelection::All,
                }),
            ),
            (
                "appel/all",
                Box::new(Appel {
                    edges: EdgeSelection::All,
                }),
            ),
            ("appel/feature", Box::new(Appel { edges: feature })),
        ];
        for (label, m) in methods {
            if m.domain().violation_in(&view).is_some() {
                continue;
            }
            g.bench_function(format!("{label}/{name}/1-thread"), |b| {
                b.iter(|| pool.install(|| black_box(m.render(&view))))
            });
        }
        if ConvexBackface::default().violation(&view).is_none() {
            g.bench_function(format!("convex-backface/{name}"), |b| {
                b.iter(|| black_box(ConvexBackface::default().render(&view)))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
