//! The registry of hidden-surface methods: one enum, one match. A new method is added here
//! (name, constructor, cost) and is then run by `render`, `verify`, `bench` and `stress`.

use raster_core::{HiddenSurface, Shot};
use visibility_image::{RayCast, RayCastBrute, ZBuffer};

/// Every registered hidden-surface method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Method {
    /// The z-buffer (visibility-image).
    #[value(name = "zbuffer")]
    ZBuffer,
    /// Visible-surface ray casting through the BVH (visibility-image).
    #[value(name = "raycast")]
    RayCast,
    /// Ray casting against every triangle (visibility-image), the reference loop.
    #[value(name = "raycast-brute")]
    RayCastBrute,
}

impl Method {
    /// All methods, in table order.
    pub const ALL: [Method; 3] = [Method::ZBuffer, Method::RayCast, Method::RayCastBrute];

    /// The method object.
    pub fn instance(self) -> Box<dyn HiddenSurface> {
        match self {
            Method::ZBuffer => Box::new(ZBuffer::default()),
            Method::RayCast => Box::new(RayCast),
            Method::RayCastBrute => Box::new(RayCastBrute),
        }
    }

    /// Stable name.
    pub fn name(self) -> &'static str {
        match self {
            Method::ZBuffer => "zbuffer",
            Method::RayCast => "raycast",
            Method::RayCastBrute => "raycast-brute",
        }
    }

    /// The run-time-against-error curves of this method's quality knobs (`cargo xtask
    /// bench`): register a new method's curves here.
    pub fn curves(self, ctx: &crate::bench::Ctx) -> anyhow::Result<Vec<crate::bench::Curve>> {
        Ok(match self {
            Method::ZBuffer => vec![crate::bench::depth_storage_curve(ctx)?],
            Method::RayCast => vec![crate::bench::bvh_preset_curve(ctx)?],
            Method::RayCastBrute => vec![crate::bench::brute_curve(ctx)?],
        })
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
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Method;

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
