//! The simple depth-sort painter (the painter's algorithm as usually first taught, e.g. Foley
//! et al. 1990, 15.5): every polygon sorted by one depth key, farthest first, and painted, no
//! tests and no splitting. Fast and approximate: wrong wherever polygons overlap in depth and
//! the key orders them wrongly (long polygons, interpenetration, cyclic overlap); its
//! mismatches against ray casting are measured by `cargo xtask bench` and reported, not
//! failed, by `verify` ([`raster_core::HiddenSurface::exact`] is false).
//!
//! The keys are taken on the clipped polygon (what is drawn): its nearest vertex depth, its
//! farthest, or the mean of its vertex depths. Ties keep scene order (a stable sort). Back
//! faces are culled where that is exact. Cost: O(n log n) plus painting.

use rayon::prelude::*;

use raster_core::{ClipScratch, HiddenSurface, Rendered, Report, ScreenPolygon, Side, View};

use crate::order::ord_key;
use crate::paint::{Paint, paint};

/// The depth a polygon is sorted by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum DepthKey {
    /// Its nearest point's depth.
    Nearest,
    /// Its farthest point's depth.
    Farthest,
    /// The mean depth of its vertices.
    #[default]
    Centroid,
}

impl DepthKey {
    /// Every key.
    pub const ALL: [DepthKey; 3] = [DepthKey::Nearest, DepthKey::Farthest, DepthKey::Centroid];

    /// Stable name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            DepthKey::Nearest => "nearest",
            DepthKey::Farthest => "farthest",
            DepthKey::Centroid => "centroid",
        }
    }
}

/// The simple depth-sort painter.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DepthSort {
    /// Sort key.
    pub key: DepthKey,
    /// Painting strategy.
    pub paint: Paint,
}

impl HiddenSurface for DepthSort {
    fn name(&self) -> &'static str {
        "depth-sort"
    }

    fn exact(&self) -> bool {
        false
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let cull = view.backface_cullable();
        let faces = view.scene().faces();
        let polys = view.polygons();
        let culled: Vec<bool> = polys
            .par_iter()
            .map(|p| {
                cull[faces[p.face as usize].object as usize]
                    && p.plane()
                        .is_none_or(|pl| view.anchor_facing(pl.anchor) == Side::Back)
            })
            .collect();
        let mut keyed: Vec<(u64, usize, ScreenPolygon)> = polys
            .par_iter()
            .zip(&culled)
            .enumerate()
            .filter(|(_, (_, c))| !**c)
            .map_init(ClipScratch::default, |s, (i, (p, _))| {
                let sp = view.screen_polygon(p, s)?;
                // Clip-space z is the view depth.
                let d = sp.clip.iter().map(|c| c.z);
                let key = match self.key {
                    DepthKey::Nearest => d.fold(f64::INFINITY, f64::min),
                    DepthKey::Farthest => d.fold(f64::NEG_INFINITY, f64::max),
                    DepthKey::Centroid => d.sum::<f64>() / sp.clip.len() as f64,
                };
                Some((ord_key(key), i, sp))
            })
            .flatten()
            .collect();
        // Farthest first; ties in scene order.
        keyed.par_sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
        let order: Vec<ScreenPolygon> = keyed.into_iter().map(|k| k.2).collect();
        let (visible, pc) = paint(view, &order, self.paint);
        let mut report = Report::default();
        report.add("polygons", polys.len() as u64);
        report.add(
            "backfaces_culled",
            culled.iter().filter(|&&c| c).count() as u64,
        );
        pc.report(&mut report);
        Rendered { visible, report }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use visibility_image::ZBuffer;

    #[test]
    fn the_depth_sort_is_exact_on_separated_convex_solids_and_wrong_on_interpenetration() {
        let shot = testkit::scenes::embedded("platonic_solids", 96, 96).unwrap();
        let view = shot.view().unwrap();
        let z = ZBuffer::default().render(&view).visible;
        let r = DepthSort::default().render(&view);
        assert_eq!(r.visible.compare(&z, &view).mismatches, 0, "{}", r.report);
        let shot = testkit::scenes::cyclic_overlap(96, 96);
        let view = shot.view().unwrap();
        let z = ZBuffer::default().render(&view).visible;
        let wrong = DepthKey::ALL
            .iter()
            .map(|&key| {
                let r = DepthSort {
                    key,
                    ..DepthSort::default()
                }
                .render(&view);
                r.visible.compare(&z, &view).mismatches
            })
            .min()
            .unwrap();
        assert!(
            wrong > 0,
            "no order of the three sticks is right, whatever the key"
        );
    }
}
