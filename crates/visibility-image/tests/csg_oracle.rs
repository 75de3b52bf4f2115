//! Both boolean-operation methods (`obuffer-csg`, `raycast-csg`) against the closed-form
//! oracle of testkit (`csg_oracle`: Cyrus–Beck intervals of convex operands combined as in
//! Roth 1982, sharing no code with `csg_first`, `CsgOp::apply`, the BVH or the
//! rasterizers) on union, intersection and difference of boxes and spheres, a bore whose
//! inner wall shows, operands poking out of both sides of each other, in perspective and
//! orthographic views: no mismatch outside the tie band of CONVENTIONS.md.
//!
//! Mutants seen to fail here (and to pass the O-buffer-against-ray-casting test in
//! `obuffer.rs`, which shares the code they change): `CsgOp::apply`'s difference made
//! `a && b` (csg-boxes-difference: 2666 mismatched pixels for obuffer-csg; csg-bore: 4928),
//! and `csg_first` ignoring the state a ray starts in (csg-eye-inside-intersection: 4860).
//! The O-buffer's choice between the solid and a nearer other object reversed fails
//! csg-boxes-union (1653).

use raster_core::{BACKGROUND, Framebuffer, HiddenSurface, Shot, VisibleSet};
use testkit::csg_oracle;
use visibility_image::{OBufferCsg, RayCastCsg};

/// Pixels of `v` that show a face of object `object` of the shot's scene.
fn pixels_of_object(shot: &Shot, v: &VisibleSet, object: u32) -> u64 {
    let o = &shot.scene.objects()[object as usize];
    let faces = o.first_face..o.first_face + o.face_count;
    v.ids()
        .as_slice()
        .iter()
        .filter(|id| faces.contains(id))
        .count() as u64
}

/// Renders `shot` with both methods and compares each with the oracle; the oracle's
/// visible set and the methods' sets, after asserting no mismatch.
fn check(name: &str, shot: &Shot) -> (VisibleSet, [VisibleSet; 2]) {
    let view = shot.view().unwrap();
    let oracle = csg_oracle::visible_set(shot).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(oracle.covered() > 0, "{name}: the oracle sees nothing");
    let methods: [&dyn HiddenSurface; 2] = [&OBufferCsg, &RayCastCsg];
    let sets = methods.map(|m| {
        let r = m.render_checked(&view).unwrap();
        let cmp = r.visible.compare(&oracle, &view);
        println!(
            "{name}: {} equal {} ties {} mismatches {}",
            m.name(),
            cmp.equal,
            cmp.ties(),
            cmp.mismatches
        );
        assert_eq!(
            cmp.mismatches,
            0,
            "{name}: {} against the oracle at {:?}",
            m.name(),
            &cmp.mismatch_positions[..cmp.mismatch_positions.len().min(5)]
        );
        r.visible
    });
    (oracle, sets)
}

#[test]
fn both_csg_methods_match_the_closed_form_oracle() {
    for case in testkit::scenes::csg_cases(128, 112) {
        let (oracle, sets) = check(&case.name, &case.shot);
        let csg = case.shot.scene.csg().unwrap();
        // The second operand shows: as itself (union), as the solid's boundary inside the
        // first (intersection), or as a wall cut into the first (difference).
        let b = pixels_of_object(&case.shot, &oracle, csg.b);
        assert!(
            b > 0,
            "{}: no face of the second operand visible",
            case.name
        );
        for s in &sets {
            assert!(pixels_of_object(&case.shot, s, csg.b) > 0, "{}", case.name);
        }
    }
}

/// The bore: the inner wall (faces of the subtracted box) is visible in the oracle and in
/// both methods, and the background shows through the bore, in both projections.
#[test]
fn the_bore_shows_its_inner_wall_and_the_background_through_it() {
    for (name, shot) in [
        ("csg-bore", testkit::scenes::csg_bore(144, 112)),
        (
            "csg-bore-orthographic",
            testkit::scenes::csg_bore_orthographic(144, 112),
        ),
    ] {
        let (oracle, sets) = check(name, &shot);
        let wall = pixels_of_object(&shot, &oracle, 1);
        assert!(wall > 100, "{name}: only {wall} pixels of inner wall");
        // Background inside the block's outline: the ray passed through the bore. The
        // block's front face (+z, face 1) is seen around the hole on every side.
        let through = (0..shot.height)
            .flat_map(|y| (0..shot.width).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                oracle.ids().get(x, y) == BACKGROUND
                    && (0..x).any(|x0| oracle.ids().get(x0, y) == 1)
                    && (x..shot.width).any(|x1| oracle.ids().get(x1, y) == 1)
            })
            .count();
        assert!(through > 0, "{name}: nothing seen through the bore");
        for s in &sets {
            let w = pixels_of_object(&shot, s, 1);
            assert!(w > 100, "{name}: the method shows {w} pixels of inner wall");
        }
    }
}
