//! Every list-priority method on the bunny of ../shared/models at 512x512 (the embedded Spot
//! and Cornell box when that folder is absent): the one-time builds (BSP tree, octree,
//! clusters) apart from the time per view, each painting strategy, and the simple depth sort.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use raster_core::{HiddenSurface, Shot};
use visibility_list_priority::{
    Bsp, BspParams, BspTree, Clusters, DepthSort, Newell, Octree, OctreeParams, OctreeTree, Paint,
    Schumacker, Sources,
};

fn scenes() -> Vec<(String, Shot)> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/models/bunny.toml");
    if p.exists() {
        let mut shot = raster_io::load_scene(&p).expect("shared model loads").shot;
        shot.width = 512;
        shot.height = 512;
        return vec![("bunny".into(), shot)];
    }
    eprintln!(
        "{} is absent: benchmarking Spot and the Cornell box",
        p.display()
    );
    vec![
        (
            "spot".into(),
            testkit::scenes::embedded("spot", 512, 512).expect("embedded"),
        ),
        ("cornell_box".into(), testkit::scenes::cornell_box(512, 512)),
    ]
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("list_priority");
    g.sample_size(10);
    for (name, shot) in scenes() {
        let view = shot.view().unwrap();
        let sources = Sources::new(&shot.scene);
        g.bench_function(format!("bsp-build/{name}"), |b| {
            b.iter(|| black_box(BspTree::of_sources(&sources, &BspParams::default())))
        });
        let tree = BspTree::of_sources(&sources, &BspParams::default());
        g.bench_function(format!("octree-build/{name}"), |b| {
            b.iter(|| black_box(OctreeTree::of_sources(&sources, &OctreeParams::default())))
        });
        let oct = OctreeTree::of_sources(&sources, &OctreeParams::default());
        for paint in Paint::ALL {
            let p = paint.name();
            let bsp = Bsp {
                paint,
                ..Bsp::default()
            };
            g.bench_function(format!("bsp-view/{p}/{name}"), |b| {
                b.iter(|| black_box(bsp.render_with(&view, &sources, &tree)))
            });
            let octree = Octree {
                paint,
                ..Octree::default()
            };
            g.bench_function(format!("octree-view/{p}/{name}"), |b| {
                b.iter(|| black_box(octree.render_with(&view, &sources, &oct)))
            });
            g.bench_function(format!("newell/{p}/{name}"), |b| {
                b.iter(|| black_box(Newell { paint }.render(&view)))
            });
            g.bench_function(format!("depth-sort/{p}/{name}"), |b| {
                b.iter(|| {
                    black_box(
                        DepthSort {
                            paint,
                            ..DepthSort::default()
                        }
                        .render(&view),
                    )
                })
            });
        }
        if let Ok(clusters) = Clusters::build(&shot.scene) {
            g.bench_function(format!("schumacker-build/{name}"), |b| {
                b.iter(|| black_box(Clusters::build(&shot.scene).is_ok()))
            });
            g.bench_function(format!("schumacker-view/{name}"), |b| {
                b.iter(|| black_box(Schumacker::default().render_with(&view, &clusters)))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
