//! List-priority (painter's) visibility: the surfaces are put in priority order in object
//! space, then painted in image space, back to front or front to back into a mask
//! ([`paint()`]). Every method is a [`raster_core::HiddenSurface`]:
//!
//! - [`DepthSort`]: sort by a depth key, no splitting (the fast, approximate baseline);
//! - [`Newell`]: Newell, Newell and Sancha's depth sort (1972), exact: the test sequence for
//!   overlapping pairs, reordering, and splitting of cyclic and interpenetrating polygons;
//! - [`Bsp`]: a BSP tree (Fuchs, Kedem and Naylor 1980) built once, traversed per view;
//! - [`Octree`]: an octree of the scene, octants in viewpoint order, a BSP tree per leaf;
//! - [`Schumacker`]: clusters separated by planes (Schumacker et al. 1969), fixed priorities
//!   inside clusters where the geometry allows.
//!
//! All fill the same clipped screen polygons as the z-buffer with the same rules, so an
//! exact order gives exactly the z-buffer's visible set. This crate never depends on the
//! other two visibility crates (ARCHITECTURE.md).

pub mod bsp;
pub mod depth_sort;
pub mod newell;
pub mod octree;
pub mod order;
pub mod paint;
pub mod schumacker;

pub use bsp::{Bsp, BspParams, BspStats, BspTree, Splitter};
pub use depth_sort::{DepthKey, DepthSort};
pub use newell::Newell;
pub use octree::{Octree, OctreeParams, OctreeStats, OctreeTree};
#[allow(deprecated)]
pub use order::Fragment;
pub use order::{Eye, PolygonPiece, Sources};
pub use paint::{Paint, PaintCounts, paint};
pub use schumacker::{ClusterError, Clusters, Schumacker};

/// The shared vocabulary this crate's API speaks (scenes, cameras, views, visible sets),
/// re-exported so that depending on this crate alone is enough.
pub use raster_core;

#[cfg(test)]
mod tests {
    use raster_core::HiddenSurface;
    use visibility_image::ZBuffer;

    use super::*;

    fn methods() -> Vec<Box<dyn HiddenSurface>> {
        let mut v: Vec<Box<dyn HiddenSurface>> = Vec::new();
        for paint in Paint::ALL {
            v.push(Box::new(Bsp {
                paint,
                ..Bsp::default()
            }));
        }
        for paint in Paint::ALL {
            v.push(Box::new(Newell { paint }));
        }
        for paint in Paint::ALL {
            v.push(Box::new(Schumacker { paint }));
        }
        for paint in Paint::ALL {
            v.push(Box::new(Octree {
                paint,
                ..Octree::default()
            }));
        }
        v
    }

    /// Every exact ordering, painted either way, gives the z-buffer's visible set on the
    /// whole suite (outside ties), and the two strategies give the same set bit for bit.
    #[test]
    fn every_exact_order_agrees_with_the_zbuffer() {
        for case in testkit::scenes::suite(80, 64) {
            let view = case.shot.view().unwrap();
            let z = ZBuffer::default().render(&view).visible;
            let mut first: Option<(&str, raster_core::VisibleSet)> = None;
            for m in methods() {
                if m.violation(&view).is_some() {
                    continue;
                }
                let r = m.render(&view);
                let cmp = r.visible.compare(&z, &view);
                assert_eq!(
                    cmp.mismatches,
                    0,
                    "{} on {}: {:?} ({})",
                    m.name(),
                    case.name,
                    &cmp.mismatch_positions[..cmp.mismatch_positions.len().min(8)],
                    r.report
                );
                // The two strategies of one order give the same set, bit for bit.
                match &first {
                    Some((name, f)) if *name == m.name() => {
                        assert_eq!(f, &r.visible, "{} on {}", m.name(), case.name);
                        first = None;
                    }
                    _ => first = Some((m.name(), r.visible)),
                }
            }
        }
    }
}

/// The README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
