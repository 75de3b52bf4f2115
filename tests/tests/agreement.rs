//! Seeded property tests: the z-buffer and ray casting agree on random scenes outside the
//! tie band, and BVH ray casting equals the brute-force loop bit for bit; the exact
//! list-priority orders (Newell's sort, the BSP tree, the octree) agree with ray casting on
//! random, interpenetrating triangle soups, painted either way.

use glam::DVec3;
use proptest::prelude::*;
use raster_core::{Camera, HiddenSurface, Projection};
use visibility_image::{RayCast, RayCastBrute, ZBuffer};

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn zbuffer_and_raycast_agree(seed in any::<u64>(), n in 1usize..80, w in 8u32..72, h in 8u32..72, ortho in any::<bool>()) {
        let mut shot = testkit::scenes::random_triangles(seed, n, w, h);
        if ortho {
            shot.camera = Camera::new(DVec3::new(0.3, 0.4, 4.0), DVec3::ZERO, DVec3::Y,
                Projection::Orthographic { height: 3.0 }, 1.0, 8.0).unwrap();
        }
        let view = shot.view().unwrap();
        let z = ZBuffer::default().render(&view).visible;
        let r = RayCast.render(&view).visible;
        let cmp = z.compare(&r, &view);
        prop_assert_eq!(cmp.mismatches, 0, "mismatches at {:?}", cmp.mismatch_positions);
        let b = RayCastBrute.render(&view).visible;
        prop_assert_eq!(b, r);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, rng_seed: proptest::test_runner::RngSeed::Fixed(0x0dde), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn list_priority_orders_agree_with_raycasting(seed in any::<u64>(), n in 1usize..60, w in 8u32..64, h in 8u32..64, ortho in any::<bool>(), front_to_back in any::<bool>()) {
        use visibility_list_priority::{Bsp, Newell, Octree, OctreeParams, Paint};
        let mut shot = testkit::scenes::random_triangles(seed, n, w, h);
        if ortho {
            shot.camera = Camera::new(DVec3::new(-0.2, 0.5, 4.0), DVec3::ZERO, DVec3::Y,
                Projection::Orthographic { height: 3.0 }, 1.0, 8.0).unwrap();
        }
        let paint = if front_to_back { Paint::FrontToBack } else { Paint::BackToFront };
        let view = shot.view().unwrap();
        let r = RayCast.render(&view).visible;
        let methods: [Box<dyn HiddenSurface>; 3] = [
            Box::new(Newell { paint }),
            Box::new(Bsp { paint, ..Bsp::default() }),
            // Leaves small enough that the octree is one (not a single leaf's BSP tree).
            Box::new(Octree { paint, params: OctreeParams::deep(n) }),
        ];
        for m in methods {
            let out = m.render(&view);
            let cmp = out.visible.compare(&r, &view);
            prop_assert_eq!(cmp.mismatches, 0, "{} mismatches at {:?}", m.name(), cmp.mismatch_positions);
            if m.name() == "octree" && n >= 2 {
                let (depth, leaves) = (out.report.get("depth"), out.report.get("leaves"));
                prop_assert!(depth >= Some(2) && leaves >= Some(8), "octree of depth {:?}, {:?} leaves", depth, leaves);
            }
        }
    }
}
