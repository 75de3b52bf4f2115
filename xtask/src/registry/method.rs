//! The registry of hidden-surface methods ([`Method`]): one enum, one match. A new method is
//! added here (constructor, knob variants, curves, cost) and is then run by `render`,
//! `verify`, `bench` and `stress`. A method's name lives in one place, its
//! [`HiddenSurface::name`]: the command line, the tables and the file names all read it
//! from there.

use raster_core::{HiddenSurface, Scene, Shot};
use visibility_image::{
    DepthStorage, OBuffer, OBufferCsg, RayCast, RayCastBrute, RayCastCsg, Scanline,
    ScanlineZBuffer, Warnock, WeilerAtherton, ZBuffer,
};

use crate::curves::vocab::{Ctx, Curve};

/// Every registered hidden-surface method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// The z-buffer (visibility-image).
    ZBuffer,
    /// The scanline z-buffer: the z-buffer one band of rows at a time (visibility-image).
    ScanlineZBuffer,
    /// Visible-surface ray casting through the BVH (visibility-image).
    RayCast,
    /// Ray casting against every triangle (visibility-image), the reference loop.
    RayCastBrute,
    /// The scanline algorithm (visibility-image).
    Scanline,
    /// Warnock's area subdivision (visibility-image).
    Warnock,
    /// Weiler–Atherton polygon clipping (visibility-image).
    WeilerAtherton,
    /// The O-buffer's nearest surfaces (visibility-image).
    OBuffer,
    /// The scene's boolean operation from the O-buffer's intervals (visibility-image).
    OBufferCsg,
    /// The scene's boolean operation from ray casting's hit lists (visibility-image).
    RayCastCsg,
    /// A BSP tree (visibility-list-priority).
    Bsp,
    /// Newell, Newell and Sancha's depth sort (visibility-list-priority).
    Newell,
    /// An octree with a BSP tree per leaf (visibility-list-priority).
    Octree,
    /// Schumacker's clusters (visibility-list-priority).
    Schumacker,
    /// The simple depth-sort painter, approximate (visibility-list-priority).
    DepthSort,
    /// Back-face removal, exact for one closed convex object (visibility-object).
    ConvexBackface,
    /// The ray tracer's primary rays (raytrace): its depth-0 visible set.
    Raytrace,
}

impl clap::ValueEnum for Method {
    fn value_variants<'a>() -> &'a [Self] {
        &Method::ALL
    }
    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.name()))
    }
}

impl Method {
    /// All methods, in table order.
    pub const ALL: [Method; 17] = [
        Method::ZBuffer,
        Method::ScanlineZBuffer,
        Method::RayCast,
        Method::RayCastBrute,
        Method::Scanline,
        Method::Warnock,
        Method::WeilerAtherton,
        Method::OBuffer,
        Method::OBufferCsg,
        Method::RayCastCsg,
        Method::Bsp,
        Method::Newell,
        Method::Octree,
        Method::Schumacker,
        Method::DepthSort,
        Method::ConvexBackface,
        Method::Raytrace,
    ];

    /// The method object as verify and stress run it on `scene`: [`Method::instance`], but
    /// the octree with a leaf size that makes every scene an octree of at least three levels
    /// (`OctreeParams::deep`), not the single leaf and one BSP tree that the default leaf
    /// size of 64 makes of a small scene.
    pub fn instance_for(self, scene: &Scene) -> Box<dyn HiddenSurface> {
        match self {
            Method::Octree => Box::new(visibility_list_priority::Octree {
                params: visibility_list_priority::OctreeParams::deep(scene.face_count()),
                ..visibility_list_priority::Octree::default()
            }),
            _ => self.instance(),
        }
    }

    /// The method object.
    pub fn instance(self) -> Box<dyn HiddenSurface> {
        match self {
            Method::ZBuffer => Box::new(ZBuffer::default()),
            Method::ScanlineZBuffer => Box::new(ScanlineZBuffer::default()),
            Method::RayCast => Box::new(RayCast),
            Method::RayCastBrute => Box::new(RayCastBrute),
            Method::Scanline => Box::new(Scanline),
            Method::Warnock => Box::new(Warnock::default()),
            Method::WeilerAtherton => Box::new(WeilerAtherton),
            Method::OBuffer => Box::new(OBuffer),
            Method::OBufferCsg => Box::new(OBufferCsg),
            Method::RayCastCsg => Box::new(RayCastCsg),
            Method::Bsp => Box::new(visibility_list_priority::Bsp::default()),
            Method::Newell => Box::new(visibility_list_priority::Newell::default()),
            Method::Octree => Box::new(visibility_list_priority::Octree::default()),
            Method::Schumacker => Box::new(visibility_list_priority::Schumacker::default()),
            Method::DepthSort => Box::new(visibility_list_priority::DepthSort::default()),
            Method::ConvexBackface => Box::new(visibility_object::ConvexBackface::default()),
            Method::Raytrace => Box::new(raytrace::PrimaryRays),
        }
    }

    /// Stable name: the method's own ([`HiddenSurface::name`]).
    pub fn name(self) -> &'static str {
        self.instance().name()
    }

    /// The method's other settings of its quality knob, beside its default (for the
    /// coplanar-gap report of `stress`), with their names.
    pub fn variants(self) -> Vec<(String, Box<dyn HiddenSurface>)> {
        match self {
            Method::ZBuffer => DepthStorage::ALL
                .iter()
                .filter(|&&s| s != DepthStorage::default())
                .map(|&s| {
                    let m: Box<dyn HiddenSurface> = Box::new(ZBuffer {
                        depth: s,
                        ..ZBuffer::default()
                    });
                    (format!("{} ({})", self.name(), s.name()), m)
                })
                .collect(),
            Method::ScanlineZBuffer
            | Method::RayCast
            | Method::RayCastBrute
            | Method::Scanline
            | Method::Warnock
            | Method::WeilerAtherton
            | Method::OBuffer
            | Method::OBufferCsg
            | Method::RayCastCsg
            | Method::Bsp
            | Method::Newell
            | Method::Octree
            | Method::Schumacker
            | Method::DepthSort
            | Method::ConvexBackface
            | Method::Raytrace => Vec::new(),
        }
    }

    /// The run-time-against-error curves of this method's quality knobs (`cargo xtask
    /// bench`): register a new method's curves here.
    pub fn curves(self, ctx: &Ctx) -> anyhow::Result<Vec<Curve>> {
        use crate::curves::{image_space, list, object, raytrace};
        Ok(match self {
            Method::ZBuffer => vec![
                image_space::depth_storage_curve(ctx)?,
                image_space::saved_background_curve(ctx)?,
            ],
            Method::RayCast => vec![image_space::bvh_preset_curve(ctx)?],
            Method::RayCastBrute => vec![image_space::brute_curve(ctx)?],
            Method::Scanline | Method::ScanlineZBuffer => {
                image_space::growth_curves(ctx, self.instance().as_ref())?
            }
            Method::Warnock => {
                let mut v = image_space::growth_curves(ctx, self.instance().as_ref())?;
                v.push(image_space::warnock_coverage_curve(ctx)?);
                v.push(image_space::warnock_antialias_curve(ctx)?);
                v
            }
            Method::WeilerAtherton | Method::OBuffer => {
                image_space::growth_curves(ctx, self.instance().as_ref())?
            }
            Method::OBufferCsg | Method::RayCastCsg => Vec::new(),
            Method::Bsp => vec![list::bsp_split_curve(ctx)?, list::fly_through_curve(ctx)?],
            Method::Newell => vec![list::list_growth_curve(ctx)?],
            Method::Octree => vec![list::octree_leaf_curve(ctx)?],
            Method::Schumacker => vec![list::schumacker_curve(ctx)?],
            Method::DepthSort => vec![list::painter_curve(ctx)?],
            Method::ConvexBackface => vec![object::backface_curve(ctx)?],
            Method::Raytrace => vec![
                raytrace::depth_weight_curve(ctx)?,
                raytrace::samples_curve(ctx)?,
                raytrace::throughput_curve(ctx)?,
            ],
        })
    }

    /// The methods a run asks for: those given, or all.
    pub fn chosen(methods: &[Method]) -> Vec<Method> {
        if methods.is_empty() {
            Method::ALL.to_vec()
        } else {
            methods.to_vec()
        }
    }

    /// Why verify should not run this method on `shot` although it is in its domain (too
    /// slow to be useful), if so.
    pub fn too_costly(self, shot: &Shot) -> Option<String> {
        match self {
            Method::RayCastBrute => {
                let work = shot.scene.triangles().len() as f64
                    * f64::from(shot.width)
                    * f64::from(shot.height);
                (work > 1e9).then(|| format!("{work:.1e} ray-triangle tests"))
            }
            Method::WeilerAtherton => {
                let n = shot.scene.triangles().len();
                (n > 100_000)
                    .then(|| format!("{n} triangles, above 100000: about 11 us of clipping each"))
            }
            _ => None,
        }
    }

    /// On how many scenes of the core suite (`scenes::core_suite`: the embedded models and
    /// the generated cases) verify must run this method, not skip it: the scenes inside its
    /// domain and within its cost limit today. A domain check or a cost limit that starts
    /// refusing a scene the method handles makes verify fail.
    pub fn min_core_runs(self) -> usize {
        match self {
            Method::ZBuffer
            | Method::ScanlineZBuffer
            | Method::RayCast
            | Method::Scanline
            | Method::Warnock
            | Method::WeilerAtherton
            | Method::OBuffer
            | Method::Bsp
            | Method::Newell
            | Method::Octree
            | Method::DepthSort
            | Method::Raytrace => CORE_ALL,
            // Spot at 512 x 512 is past brute force's cost limit.
            Method::RayCastBrute => CORE_ALL - 1,
            // Interpenetrating or cyclically overlapping faces, and scenes whose faces no
            // plane separates into clusters, are outside Schumacker's domain.
            Method::Schumacker => 8,
            // One closed convex object: the chamfered cube.
            Method::ConvexBackface => 1,
            // One scene has a boolean operation: csg-difference.
            Method::OBufferCsg | Method::RayCastCsg => 1,
        }
    }

    /// Which visibility code the method runs: a reference must run another (a method
    /// checked against one that shares its traversal or its rasterization could share its
    /// bug).
    pub fn engine(self) -> Engine {
        match self {
            Method::RayCast | Method::RayCastCsg | Method::Raytrace => Engine::Bvh,
            Method::RayCastBrute => Engine::Brute,
            Method::ZBuffer
            | Method::ScanlineZBuffer
            | Method::Scanline
            | Method::Warnock
            | Method::WeilerAtherton
            | Method::OBuffer
            | Method::OBufferCsg
            | Method::Bsp
            | Method::Newell
            | Method::Octree
            | Method::Schumacker
            | Method::DepthSort
            | Method::ConvexBackface => Engine::Raster,
        }
    }

    /// What verify and stress compare this method's visible set with: a method of another
    /// [`Engine`]. Rasterizing methods are compared with ray casting; methods that trace
    /// through the BVH (ray casting, the ray tracer's primary rays) with brute force where
    /// that is affordable and with the z-buffer elsewhere; brute force with ray casting. The
    /// boolean operations are compared with each other (the O-buffer's intervals against ray
    /// casting's hit lists).
    pub fn verify_reference(self, shot: &Shot) -> Method {
        match self {
            Method::OBufferCsg => Method::RayCastCsg,
            Method::RayCastCsg => Method::OBufferCsg,
            _ => match self.engine() {
                Engine::Raster | Engine::Brute => Method::RayCast,
                Engine::Bvh if Method::RayCastBrute.too_costly(shot).is_none() => {
                    Method::RayCastBrute
                }
                Engine::Bvh => Method::ZBuffer,
            },
        }
    }
}

/// Every scene of the core suite (4 embedded models, 11 generated cases).
const CORE_ALL: usize = 15;

/// The visibility code a method runs ([`Method::engine`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Engine {
    /// Screen triangles or polygons, scan-converted with the top-left rule.
    Raster,
    /// Rays through raster-core's BVH.
    Bvh,
    /// Rays against every triangle, no acceleration structure.
    Brute,
}

#[cfg(test)]
mod tests {
    use super::Method;

    /// Each method is inside its domain and cost limit on at least its stated number of
    /// core scenes, at verify's default sizes (a domain check that refuses more fails here
    /// before verify runs).
    #[test]
    fn every_method_runs_on_its_stated_core_scenes() {
        let suite = crate::scenes::core_suite(256);
        assert_eq!(suite.len(), super::CORE_ALL, "the core suite's size");
        let mut counts = Vec::new();
        for m in Method::ALL {
            let method = m.instance();
            let n = suite
                .iter()
                .filter(|s| {
                    let view = s.shot.view().unwrap();
                    method.violation(&view).is_none() && m.too_costly(&s.shot).is_none()
                })
                .count();
            counts.push(format!("{} {n}", m.name()));
            assert!(
                n >= m.min_core_runs(),
                "{} runs on {n} core scenes, fewer than its {}",
                m.name(),
                m.min_core_runs()
            );
        }
        eprintln!("{}", counts.join(", "));
    }

    /// Every method's reference runs other visibility code than the method itself, on a
    /// scene where brute force is affordable and on one where it is not (so that a row of
    /// verify or stress can fail when the method is wrong).
    #[test]
    fn every_reference_runs_other_visibility_code() {
        let small = testkit::scenes::cornell_box(64, 48);
        let mut large = testkit::scenes::cornell_box(64, 48);
        large.width = 16384;
        large.height = 16384;
        assert!(super::Method::RayCastBrute.too_costly(&large).is_some());
        for shot in [&small, &large] {
            for m in Method::ALL {
                let r = m.verify_reference(shot);
                assert_ne!(r, m, "{} is its own reference", m.name());
                assert_ne!(
                    r.engine(),
                    m.engine(),
                    "{} and its reference {} run the same visibility code",
                    m.name(),
                    r.name()
                );
            }
        }
    }

    #[test]
    fn names_are_unique_and_parse_back() {
        use clap::ValueEnum as _;
        let mut names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        for m in Method::ALL {
            assert_eq!(Method::from_str(m.name(), false), Ok(m));
        }
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), Method::ALL.len());
    }

    /// Every registered method gives the same visible set, bit for bit, with 1, 2 and 8
    /// threads (the registry itself, so a new method is covered when it is added).
    #[test]
    fn every_registered_method_is_deterministic_across_thread_counts() {
        let shots = [
            testkit::scenes::cornell_box(70, 50),
            testkit::scenes::random_triangles(4, 120, 64, 48),
            testkit::scenes::edges_through_centres(48, 48),
            testkit::scenes::near_far_crossing(80, 60),
            testkit::scenes::embedded("spot", 64, 64).expect("embedded"),
        ];
        for m in Method::ALL {
            for shot in &shots {
                let run = |threads: usize| {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .build()
                        .unwrap();
                    pool.install(|| m.instance().render(&shot.view().unwrap()).visible)
                };
                let one = run(1);
                assert_eq!(run(2), one, "{}", m.name());
                assert_eq!(run(8), one, "{}", m.name());
            }
        }
    }
}
