//! A prepared view: a scene seen by a camera at an image size, in f64 view space, with the
//! screen-space triangles that rasterizing methods share and the BVH that ray casting uses.
//!
//! Preparation transforms every position once, `R (p - eye)` in f64 (so a scene translated by
//! 1e6 renders like the same scene at the origin). Screen triangles are clipped in
//! homogeneous space ([`crate::geom`]) against all six planes, keeping their face ids, and
//! set up for scan conversion ([`crate::raster`]); their nearness plane is that of the
//! *unclipped* triangle, so every fragment of a face gets the same depth as a ray would.

use std::sync::OnceLock;

use glam::{DVec2, DVec3, DVec4};
use rayon::prelude::*;

use crate::raster::fixed::ScreenPlane;
use crate::ray::{
    BuildPreset, Bvh, Frustum, Hit, SurfacePoint, TriangleHit, TriangleSet, WatertightRay, brute,
};
use crate::scene::world::Scene;
use crate::view::camera::Camera;

/// Largest image width or height accepted.
pub const MAX_DIMENSION: u32 = 16384;
/// Largest number of pixels accepted (8192 x 8192).
pub const MAX_PIXELS: u64 = 8192 * 8192;

/// Why a view cannot be prepared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ViewError {
    /// Zero width or height.
    #[error("image size {width}x{height}: width and height must be at least 1")]
    Empty {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
    /// Over [`MAX_DIMENSION`] or [`MAX_PIXELS`].
    #[error(
        "image size {width}x{height} is over the cap ({MAX_DIMENSION} a side, {MAX_PIXELS} pixels)"
    )]
    TooLarge {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
}

counters! {
    /// Counters of view preparation.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
    pub struct PrepareReport {
        /// Scene triangles.
        pub triangles: u64,
        /// Triangles entirely outside the view volume.
        pub culled: u64,
        /// Triangles that needed clipping.
        pub clipped: u64,
        /// Triangles with zero snapped area on screen, or edge-on to the eye: skipped.
        pub degenerate: u64,
        /// Triangles (or clipped pieces) whose bounding box holds no pixel centre, or (small
        /// triangles of [`View::binned_triangles`]) that cover none of the centres it holds;
        /// clipped pieces of zero snapped area count here too.
        pub empty: u64,
        /// Raster triangles produced.
        pub raster_triangles: u64,
        /// Small triangles resolved to the pixel fragments they cover
        /// ([`View::binned_triangles`]).
        pub small: u64,
        /// Back faces left out where culling is exact ([`View::backface_cullable`]).
        pub backfaces_culled: u64,
    }
}

impl PrepareReport {
    /// The counters by their report names, in the order the rasterizers list them.
    #[must_use]
    pub fn named(&self) -> [(&'static str, u64); 8] {
        [
            ("triangles", self.triangles),
            ("culled", self.culled),
            ("backfaces_culled", self.backfaces_culled),
            ("clipped", self.clipped),
            ("degenerate", self.degenerate),
            ("empty", self.empty),
            ("raster_triangles", self.raster_triangles),
            ("small", self.small),
        ]
    }
}

/// A point of a triangle seen through a pixel: its view depth and barycentrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleSample {
    /// View depth (positive in front of the eye).
    pub depth: f64,
    /// Weights of the triangle's three vertices (sum 1).
    pub bary: [f64; 3],
}

/// The former name of [`TriangleSample`] (the workspace had three unrelated `Fragment`s).
#[deprecated(since = "0.2.0", note = "renamed `TriangleSample`")]
pub type Fragment = TriangleSample;

/// A scene, a camera and an image size, prepared once for any number of methods.
#[derive(Debug)]
pub struct View<'s> {
    scene: &'s Scene,
    camera: Camera,
    width: u32,
    height: u32,
    hx: f64,
    hy: f64,
    positions: Vec<DVec3>,
    bvh: OnceLock<Bvh>,
}

impl<'s> View<'s> {
    /// Prepares `scene` seen by `camera` at `width` x `height` pixels.
    ///
    /// # Errors
    /// [`ViewError`] when the image size is zero or over the caps ([`MAX_DIMENSION`],
    /// [`MAX_PIXELS`]).
    pub fn new(
        scene: &'s Scene,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Self, ViewError> {
        Self::check_size(width, height)?;
        let (hx, hy) = camera.half_extent(f64::from(width) / f64::from(height));
        let positions = scene
            .positions()
            .par_iter()
            .map(|p| camera.to_view(p.as_dvec3()))
            .collect();
        Ok(Self {
            scene,
            camera: *camera,
            width,
            height,
            hx,
            hy,
            positions,
            bvh: OnceLock::new(),
        })
    }

    /// Checks an image size against the caps.
    ///
    /// # Errors
    /// [`ViewError::Empty`] for a zero width or height, [`ViewError::TooLarge`] over the caps.
    pub fn check_size(width: u32, height: u32) -> Result<(), ViewError> {
        if width == 0 || height == 0 {
            return Err(ViewError::Empty { width, height });
        }
        if width > MAX_DIMENSION
            || height > MAX_DIMENSION
            || u64::from(width) * u64::from(height) > MAX_PIXELS
        {
            return Err(ViewError::TooLarge { width, height });
        }
        Ok(())
    }

    /// The scene.
    #[must_use]
    pub fn scene(&self) -> &'s Scene {
        self.scene
    }
    /// The camera.
    #[must_use]
    pub fn camera(&self) -> &Camera {
        &self.camera
    }
    /// Image width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Image height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }
    /// View-space positions (f64), indexed like [`crate::Mesh::positions`].
    #[must_use]
    pub fn view_positions(&self) -> &[DVec3] {
        &self.positions
    }
    /// View-space vertices of scene triangle `t`.
    #[must_use]
    pub fn triangle(&self, t: u32) -> [DVec3; 3] {
        self.scene.triangles()[t as usize].map(|i| self.positions[i as usize])
    }

    /// The view-space ray through image point `(px, py)` (pixel centres at `+0.5`): origin
    /// and direction, with `direction.z == -1` so that the ray parameter is the view depth.
    #[must_use]
    #[inline]
    pub fn ray_through(&self, px: f64, py: f64) -> (DVec3, DVec3) {
        let xn = 2.0 * px / f64::from(self.width) - 1.0;
        let yn = 1.0 - 2.0 * py / f64::from(self.height);
        if self.camera.is_perspective() {
            (DVec3::ZERO, DVec3::new(xn * self.hx, yn * self.hy, -1.0))
        } else {
            (DVec3::new(xn * self.hx, yn * self.hy, 0.0), DVec3::NEG_Z)
        }
    }

    /// The ray through the centre of pixel `(x, y)`.
    #[must_use]
    #[inline]
    pub fn pixel_ray(&self, x: u32, y: u32) -> (DVec3, DVec3) {
        self.ray_through(f64::from(x) + 0.5, f64::from(y) + 0.5)
    }

    /// The frustum swept by the centre rays of pixels `x0..=x1` x `y0..=y1`, widened by
    /// 1e-3 pixel on every side (for [`Bvh::leaves_in`] and [`crate::LeafList::filter`]).
    #[must_use]
    pub fn tile_frustum(&self, x0: u32, y0: u32, x1: u32, y1: u32) -> Frustum {
        const M: f64 = 1e-3;
        let (xa, xb) = (f64::from(x0) + 0.5 - M, f64::from(x1) + 0.5 + M);
        let (ya, yb) = (f64::from(y0) + 0.5 - M, f64::from(y1) + 0.5 + M);
        Frustum::from_corner_rays([
            self.ray_through(xa, ya),
            self.ray_through(xb, ya),
            self.ray_through(xb, yb),
            self.ray_through(xa, yb),
        ])
    }

    /// Clip-space vertex `(x / hx, y / hy, depth, w)` of a view-space point.
    #[must_use]
    #[inline]
    pub fn to_clip(&self, p: DVec3) -> DVec4 {
        let d = -p.z;
        let w = if self.camera.is_perspective() { d } else { 1.0 };
        DVec4::new(p.x / self.hx, p.y / self.hy, d, w)
    }

    /// Pixel coordinates of a clip-space vertex (w > 0).
    #[must_use]
    #[inline]
    pub fn clip_to_screen(&self, c: DVec4) -> DVec2 {
        DVec2::new(
            (c.x / c.w + 1.0) * 0.5 * f64::from(self.width),
            (1.0 - c.y / c.w) * 0.5 * f64::from(self.height),
        )
    }

    /// Pixel coordinates of a view-space point in front of the eye.
    #[must_use]
    pub fn project(&self, p: DVec3) -> DVec2 {
        self.clip_to_screen(self.to_clip(p))
    }

    /// Nearness is the depth key every rasterizer compares: `1 / depth` (perspective) or
    /// `-depth` (orthographic), larger is nearer; both are affine over the image. This is
    /// the closed interval of nearness values of depths in `[near, far]`.
    #[must_use]
    pub fn nearness_range(&self) -> (f64, f64) {
        let (n, f) = (self.camera.near(), self.camera.far());
        if self.camera.is_perspective() {
            (1.0 / f, 1.0 / n)
        } else {
            (-f, -n)
        }
    }

    /// View depth of a nearness value.
    #[must_use]
    #[inline]
    pub fn nearness_to_depth(&self, k: f64) -> f64 {
        if self.camera.is_perspective() {
            1.0 / k
        } else {
            -k
        }
    }

    /// The nearness plane over the image of the plane through view-space triangle `v`, or
    /// None when the plane is edge-on (contains the eye, or is parallel to an orthographic
    /// view direction).
    #[must_use]
    pub fn nearness_plane(&self, v: [DVec3; 3]) -> Option<ScreenPlane> {
        let n = (v[1] - v[0]).cross(v[2] - v[0]);
        let c0 = n.dot(v[0]);
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let (hx, hy) = (self.hx, self.hy);
        // xn = 2 px / W - 1, yn = 1 - 2 py / H.
        let plane = if self.camera.is_perspective() {
            // 1/depth = (n . (xn hx, yn hy, -1)) / c0.
            if c0 == 0.0 {
                return None;
            }
            ScreenPlane {
                a: n.x * hx * 2.0 / w / c0,
                b: -n.y * hy * 2.0 / h / c0,
                c: (-n.x * hx + n.y * hy - n.z) / c0,
            }
        } else {
            // -depth = (c0 - nx xn hx - ny yn hy) / nz.
            if n.z == 0.0 {
                return None;
            }
            ScreenPlane {
                a: -n.x * hx * 2.0 / w / n.z,
                b: n.y * hy * 2.0 / h / n.z,
                c: (c0 + n.x * hx - n.y * hy) / n.z,
            }
        };
        plane.a.is_finite().then_some(plane)
    }

    /// Depth and perspective-correct barycentrics of scene triangle `t` at image point
    /// `(px, py)` (pixel centres at `+0.5`), from the exact intersection of the point's ray
    /// with the triangle's plane, in f64: what a rasterizing caller interpolates attributes
    /// with (`a = b0 a0 + b1 a1 + b2 a2`). Weights may be negative for points outside the
    /// triangle; None when the plane is edge-on to the ray.
    #[must_use]
    pub fn fragment(&self, t: u32, px: f64, py: f64) -> Option<TriangleSample> {
        let v = self.triangle(t);
        let (o, d) = self.ray_through(px, py);
        let n = (v[1] - v[0]).cross(v[2] - v[0]);
        let den = n.dot(d);
        if den == 0.0 || !den.is_finite() {
            return None;
        }
        let depth = n.dot(v[0] - o) / den;
        let p = o + d * depth;
        // Barycentrics from sub-triangle areas along the normal.
        let area = n.length_squared();
        let b1 = (p - v[0]).cross(v[2] - v[0]).dot(n) / area;
        let b2 = (v[1] - v[0]).cross(p - v[0]).dot(n) / area;
        Some(TriangleSample {
            depth,
            bary: [1.0 - b1 - b2, b1, b2],
        })
    }

    /// Per object: may its back faces be culled in this view without changing the visible
    /// set? Yes when the object is closed and outward oriented ([`crate::SceneTraits`]) and
    /// lies entirely at view depth `>= near` (and `> 0`): then every ray that reaches it
    /// starts outside it and enters through a front face, nearer than any back face behind
    /// it, and no near-plane cut exposes its inside. Decided once per view.
    #[must_use]
    pub fn backface_cullable(&self) -> Vec<bool> {
        let scene = self.scene;
        let traits = scene.traits();
        let near = self.camera.near();
        scene
            .objects()
            .iter()
            .enumerate()
            .map(|(o, obj)| {
                traits.outward_objects[o]
                    && (obj.first_face..obj.first_face + obj.face_count).all(|f| {
                        scene.face_vertices(f).iter().all(|&i| {
                            let d = -self.positions[i as usize].z;
                            d >= near && d > 0.0
                        })
                    })
            })
            .collect()
    }

    /// True when view-space triangle `v` (wound as in the scene) faces away from the eye.
    #[must_use]
    #[inline]
    pub fn is_back_facing(&self, v: &[DVec3; 3]) -> bool {
        let n = (v[1] - v[0]).cross(v[2] - v[0]);
        if self.camera.is_perspective() {
            n.dot(v[0]) > 0.0
        } else {
            n.z < 0.0
        }
    }

    /// The BVH over the view-space triangles, built on first use and kept. Preset `Fast`:
    /// `cargo xtask bench` measured it building 1.4-1.7x faster than `Medium` while tracing
    /// as fast or faster on the bunny, the dragon and Spot.
    ///
    /// The build runs rayon jobs (obvhs's parallel build). Make the first call outside any
    /// rayon job that other jobs needing the BVH may run beside (before a `par_iter`, not in
    /// it): a worker waiting for its own unfinished build would block.
    pub fn bvh(&self) -> &Bvh {
        self.bvh.get_or_init(|| self.build_bvh(BuildPreset::Fast))
    }

    /// A new BVH over the view-space triangles with a preset (for comparing presets; the
    /// result of every query is the same).
    #[must_use]
    pub fn build_bvh(&self, preset: BuildPreset) -> Bvh {
        Bvh::build(&self.triangle_set(), preset)
    }

    /// The scene's triangles in view space, in scene triangle order.
    #[must_use]
    pub fn triangle_set(&self) -> TriangleSet {
        let n = self.scene.triangles().len() as u32;
        TriangleSet {
            vertices: (0..n).into_par_iter().map(|t| self.triangle(t)).collect(),
            faces: self.scene.triangle_faces().to_vec(),
        }
    }

    /// The point of scene triangle `t` under the centre of pixel `(x, y)`, in view space,
    /// with its error bound and geometric normal, for spawning rays from a visible surface
    /// (shadow rays of the local model): the watertight hit of the pixel's ray on the
    /// triangle, or, where that test misses it (a centre on or just past an edge, which the
    /// visible set may still give the triangle: a tie), the ray's intersection with the
    /// triangle's plane, its barycentrics a little outside. None where the triangle has no
    /// plane or lies edge-on to the ray.
    #[must_use]
    pub fn surface_at(&self, x: u32, y: u32, t: u32) -> Option<SurfacePoint> {
        let v = self.triangle(t);
        let (o, d) = self.pixel_ray(x, y);
        let wr = WatertightRay::new(o, d);
        if let Some(h) = wr.intersect(v[0], v[1], v[2], f64::NEG_INFINITY, f64::INFINITY) {
            return Some(h.surface(v));
        }
        let (e1, e2) = (v[1] - v[0], v[2] - v[0]);
        let n = e1.cross(e2);
        let (area2, denom) = (n.length_squared(), n.dot(d));
        if area2 == 0.0 || denom == 0.0 || !area2.is_finite() || !denom.is_finite() {
            return None;
        }
        let s = n.dot(v[0] - o) / denom;
        let r = o + d * s - v[0];
        let hit = TriangleHit {
            t: s,
            u: e2.cross(n).dot(r) / area2,
            v: n.cross(e1).dot(r) / area2,
        };
        let sp = hit.surface(v);
        sp.point.is_finite().then_some(sp)
    }

    /// The closest hit by testing every triangle of the view: the reference for [`Bvh`]
    /// (the same hit, by the same tie rule).
    #[must_use]
    pub fn closest_hit_brute(
        &self,
        origin: DVec3,
        dir: DVec3,
        tmin: f64,
        tmax: f64,
    ) -> Option<Hit> {
        let faces = self.scene.triangle_faces();
        brute(
            (0..faces.len() as u32).map(|t| (self.triangle(t), faces[t as usize], t)),
            origin,
            dir,
            tmin,
            tmax,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::builder::SceneBuilder;
    use crate::view::camera::Projection;
    use glam::Vec3;

    fn one_triangle(ortho: bool) -> (Scene, Camera) {
        let mut b = SceneBuilder::new();
        let v = [
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -0.5, -1.0),
            Vec3::new(0.0, 1.0, 0.5),
        ]
        .map(|p| b.position(p));
        b.face(&v, 0);
        let proj = if ortho {
            Projection::Orthographic { height: 3.0 }
        } else {
            Projection::Perspective { fovy_deg: 50.0 }
        };
        (
            b.build().unwrap(),
            Camera::new(
                DVec3::new(0.3, 0.2, 5.0),
                DVec3::ZERO,
                DVec3::Y,
                proj,
                1.0,
                10.0,
            )
            .unwrap(),
        )
    }

    #[test]
    fn fragments_at_vertices_and_centroid() {
        for ortho in [false, true] {
            let (scene, cam) = one_triangle(ortho);
            let view = View::new(&scene, &cam, 64, 48).unwrap();
            let v = view.triangle(0);
            for (k, p) in v.iter().enumerate() {
                let s = view.project(*p);
                let f = view.fragment(0, s.x, s.y).unwrap();
                assert!((f.depth + p.z).abs() < 1e-9, "depth at vertex {k}");
                for j in 0..3 {
                    let want = if j == k { 1.0 } else { 0.0 };
                    assert!(
                        (f.bary[j] - want).abs() < 1e-9,
                        "ortho={ortho} vertex {k}: {:?}",
                        f.bary
                    );
                }
            }
            // The projected centroid (perspective: not the screen centroid) has weights 1/3.
            let c = (v[0] + v[1] + v[2]) / 3.0;
            let s = view.project(c);
            let f = view.fragment(0, s.x, s.y).unwrap();
            assert!(
                f.bary.iter().all(|b| (b - 1.0 / 3.0).abs() < 1e-9),
                "{:?}",
                f.bary
            );
            // The nearness plane agrees with the fragment depth.
            let plane = view.nearness_plane(v).unwrap();
            let k = plane.a * s.x + plane.b * s.y + plane.c;
            assert!((view.nearness_to_depth(k) - f.depth).abs() < 1e-9);
        }
    }
}
