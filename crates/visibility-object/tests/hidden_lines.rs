//! Roberts and Appel against independent answers: the z-buffer's id map (line check), one
//! another, analytic intersection lines, domains and thread counts.

use glam::{DVec3, Vec3};
use raster_core::{
    Camera, EdgeSelection, HiddenLine, HiddenSurface, LineKind, Material, Projection, Requirement,
    SceneBuilder, Shot, check_lines,
};
use visibility_image::ZBuffer;
use visibility_object::{Appel, Roberts};

const ALL: EdgeSelection = EdgeSelection::All;

fn generated(name: &str, size: u32) -> Shot {
    testkit::scenes::generated(size, size)
        .into_iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no generated scene {name}"))
        .shot
}

/// The line check of `m` on `shot`, at the check's resolution (the median face 8 px
/// across): every fraction at least 0.999 and no wrong stretch over 3 px.
fn assert_checks(m: &dyn HiddenLine, shot: &Shot, what: &str) {
    let (w, h) = raster_core::line_check_size(&shot.view().unwrap());
    let view = raster_core::View::new(&shot.scene, &shot.camera, w, h).unwrap();
    let z = ZBuffer::default().render(&view).visible;
    let r = m.render_checked(&view).expect("in the domain");
    let c = check_lines(&view, &r.lines, &z);
    assert!(
        c.failures().is_empty(),
        "{} on {what} ({w}x{h}): {:?} {c:?} ({})",
        m.name(),
        c.failures(),
        r.report
    );
    assert!(c.visible_samples > 100, "{what}: nothing drawn");
}

#[test]
fn appel_passes_the_line_check_on_closed_open_and_interpenetrating_scenes() {
    for name in ["platonic_solids", "chamfer_cube", "cornell_box", "spot"] {
        let shot = testkit::scenes::embedded(name, 160, 160).unwrap();
        assert_checks(&Appel { edges: ALL }, &shot, name);
    }
    for name in [
        "interpenetrating-boxes",
        "csg-difference",
        "concave-face",
        "cyclic-overlap",
        "orthographic",
    ] {
        assert_checks(&Appel { edges: ALL }, &generated(name, 160), name);
    }
}

#[test]
fn roberts_passes_the_line_check_and_agrees_with_appel() {
    for shot in [
        testkit::scenes::embedded("platonic_solids", 160, 160).unwrap(),
        testkit::scenes::embedded("chamfer_cube", 160, 160).unwrap(),
        generated("orthographic", 160),
    ] {
        assert_checks(&Roberts { edges: ALL }, &shot, "convex scene");
        let view = shot.view().unwrap();
        let r = Roberts { edges: ALL }.render(&view).lines;
        let a = Appel { edges: ALL }.render(&view).lines;
        let total = a.length(true) + a.length(false);
        assert!(
            (r.length(true) - a.length(true)).abs() <= 1e-6 * total,
            "roberts {} appel {}",
            r.length(true),
            a.length(true)
        );
        assert!((r.length(false) - a.length(false)).abs() <= 1e-6 * total);
    }
}

/// Two cubes overlapping in a corner: [-1, 1]^3 and [0, 2]^3 meet along six unit segments.
fn corner_pair() -> Shot {
    let mut b = SceneBuilder::new();
    let m = b.material(Material::default());
    b.object("a");
    testkit::meshes::add_box(&mut b, Vec3::splat(-1.0), Vec3::splat(1.0), m);
    b.object("b");
    testkit::meshes::add_box(&mut b, Vec3::splat(0.0), Vec3::splat(2.0), m);
    Shot {
        scene: b.build().unwrap(),
        camera: Camera::new(
            DVec3::new(6.0, -4.0, 3.0),
            DVec3::splat(0.5),
            DVec3::Y,
            Projection::Perspective { fovy_deg: 40.0 },
            0.5,
            40.0,
        )
        .unwrap(),
        width: 200,
        height: 200,
    }
}

#[test]
fn the_intersection_lines_of_two_cubes_are_six_unit_segments_and_are_drawn() {
    let shot = corner_pair();
    let view = shot.view().unwrap();
    let lines = visibility_object::lines::intersection_lines(&view);
    let length: f64 = lines.iter().map(|l| (l.b - l.a).length()).sum();
    assert!(
        (length - 6.0).abs() < 1e-9,
        "{length} over {} lines",
        lines.len()
    );
    let r = Appel { edges: ALL }.render(&view);
    assert!(r.report.get("intersection_lines").unwrap() >= 6);
    let drawn: f64 = r
        .lines
        .segments
        .iter()
        .filter(|s| s.kind == LineKind::Intersection && s.visible)
        .map(|s| s.length())
        .sum();
    assert!(drawn > 20.0, "visible intersection lines: {drawn} px");
    assert_checks(&Appel { edges: ALL }, &shot, "two cubes");
    // Roberts does not draw intersection lines: its domain excludes them.
    assert_eq!(
        Roberts { edges: ALL }
            .render_checked(&view)
            .unwrap_err()
            .requirement,
        Requirement::NoIntersectingFaces
    );
}

#[test]
fn outside_their_domains_the_methods_say_which_requirement_fails() {
    let spot = testkit::scenes::embedded("spot", 64, 64).unwrap();
    let e = Roberts { edges: ALL }
        .render_checked(&spot.view().unwrap())
        .unwrap_err();
    assert_eq!(e.requirement, Requirement::ConvexObjects);
    assert!(e.to_string().contains("roberts"), "{e}");
    let crossing = generated("near-far-crossing", 64);
    let e = Appel { edges: ALL }
        .render_checked(&crossing.view().unwrap())
        .unwrap_err();
    assert_eq!(e.requirement, Requirement::BeyondNearPlane);
}

#[test]
fn feature_drawings_are_a_subset_of_every_edge() {
    let shot = testkit::scenes::embedded("spot", 128, 128).unwrap();
    let view = shot.view().unwrap();
    let all = Appel { edges: ALL }.render(&view).lines;
    let feature = Appel {
        edges: EdgeSelection::Feature { crease_deg: 30.0 },
    }
    .render(&view)
    .lines;
    assert!(feature.length(true) < all.length(true));
    assert!(feature.length(true) > 0.0);
    let z = ZBuffer::default().render(&view).visible;
    let c = check_lines(&view, &feature, &z);
    assert!(
        c.soundness() >= 0.999 && c.hidden_soundness() >= 0.999,
        "{c:?}"
    );
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let shots = [
        testkit::scenes::embedded("spot", 96, 96).unwrap(),
        generated("interpenetrating-boxes", 96),
        testkit::scenes::embedded("platonic_solids", 96, 96).unwrap(),
    ];
    for shot in &shots {
        let view = shot.view().unwrap();
        let run = |threads: usize, m: &dyn HiddenLine| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| m.render(&view))
        };
        let methods: Vec<Box<dyn HiddenLine>> = vec![
            Box::new(Appel { edges: ALL }),
            Box::new(Roberts { edges: ALL }),
        ];
        for m in &methods {
            if m.domain().violation_in(&view).is_some() {
                continue;
            }
            let one = run(1, m.as_ref());
            assert_eq!(run(2, m.as_ref()), one, "{}", m.name());
            assert_eq!(run(8, m.as_ref()), one, "{}", m.name());
        }
    }
}

#[test]
fn the_check_fails_a_drawing_with_visibility_flipped() {
    for shot in [
        testkit::scenes::embedded("platonic_solids", 128, 128).unwrap(),
        generated("random-triangles", 128),
    ] {
        let view = shot.view().unwrap();
        let z = ZBuffer::default().render(&view).visible;
        let mut lines = Appel { edges: ALL }.render(&view).lines;
        for s in &mut lines.segments {
            s.visible = !s.visible;
        }
        let c = check_lines(&view, &lines, &z);
        // Hidden soundness looks 1 px around: the faces beside a visible edge are often
        // nearer than it, so it is the weakest of the three.
        assert!(
            c.soundness() < 0.9 && c.completeness() < 0.9 && c.hidden_soundness() < 0.99,
            "{c:?}"
        );
    }
}
/// World positions (f32, as loaded) of the beetle's vertices around a flat fold of its mesh
/// (../shared/models/beetle.obj: the Utah VW Bug as re-made in Blender), by vertex id.
const FOLD_POSITIONS: [(u32, [f32; 3]); 26] = [
    (337, [-0.189978, 0.47745, 0.143756]),
    (338, [-0.189978, 0.483446, 0.139171]),
    (339, [-0.19553, 0.480227, 0.142147]),
    (340, [-0.194364, 0.475841, 0.148102]),
    (341, [-0.191145, 0.476863, 0.148102]),
    (342, [-0.194364, 0.484612, 0.139171]),
    (343, [-0.19553, 0.469846, 0.131727]),
    (344, [-0.19553, 0.468235, 0.148102]),
    (352, [-0.18837, 0.488998, 0.137682]),
    (354, [-0.194364, 0.490607, 0.137682]),
    (360, [-0.194364, 0.48783, 0.131727]),
    (449, [-0.18515, 0.47745, 0.238901]),
    (450, [-0.189978, 0.475841, 0.238901]),
    (453, [-0.189978, 0.476863, 0.162988]),
    (454, [-0.192753, 0.475841, 0.161498]),
    (463, [-0.19553, 0.468235, 0.162988]),
    (464, [-0.194364, 0.468235, 0.197222]),
    (471, [-0.200359, 0.459466, 0.195733]),
    (473, [-0.201525, 0.459466, 0.161498]),
    (487, [-0.203134, 0.441537, 0.13024]),
    (488, [-0.201525, 0.457855, 0.131727]),
    (850, [-0.197139, 0.468235, 0.112376]),
    (852, [-0.201525, 0.462241, 0.112376]),
    (860, [-0.19553, 0.472623, 0.112376]),
    (901, [-0.194364, 0.478618, 0.11982]),
    (903, [-0.194364, 0.486221, 0.124285]),
];

/// Its triangles there, by vertex id, as wound in the model.
const FOLD_TRIANGLES: [[u32; 3]; 32] = [
    [337, 338, 339],
    [337, 339, 340],
    [337, 340, 341],
    [339, 338, 342],
    [339, 342, 343],
    [339, 344, 340],
    [339, 343, 344],
    [342, 338, 352],
    [342, 352, 354],
    [343, 342, 354],
    [343, 354, 360],
    [449, 453, 454],
    [450, 449, 454],
    [453, 341, 340],
    [454, 453, 340],
    [450, 454, 463],
    [464, 450, 463],
    [454, 340, 344],
    [463, 454, 344],
    [473, 464, 463],
    [471, 473, 488],
    [487, 471, 488],
    [488, 473, 463],
    [463, 344, 343],
    [488, 463, 343],
    [488, 852, 487],
    [852, 488, 343],
    [850, 852, 343],
    [860, 850, 343],
    [860, 343, 901],
    [901, 343, 903],
    [903, 343, 360],
];

/// The beetle's patch around a flat fold (two coplanar triangles folded onto each other,
/// 578 and 868, and the fold edge 343-463 of 868 and 869 crossed by edge 339-344 within
/// 2e-20 of its depth), seen from the beetle scene's camera.
fn beetle_fold() -> Shot {
    let mut b = SceneBuilder::new();
    let m = b.material(Material::default());
    let ids: std::collections::HashMap<u32, u32> = FOLD_POSITIONS
        .iter()
        .map(|&(v, p)| (v, b.position(Vec3::from(p))))
        .collect();
    b.object("fold");
    for t in FOLD_TRIANGLES {
        b.face(&t.map(|v| ids[&v]), m);
    }
    Shot {
        scene: b.build().unwrap(),
        camera: Camera::new(
            DVec3::new(1.19858, 0.963159, 1.22917),
            DVec3::new(-0.0456132, 0.403272, 0.233818),
            DVec3::Y,
            Projection::Perspective { fovy_deg: 30.0 },
            1.08,
            2.61,
        )
        .unwrap(),
        width: 512,
        height: 512,
    }
}

/// Regression (the beetle of ../shared/models): where an edge crosses a fold edge of the
/// mesh within rounding of its depth, whether the fold passes in front is decided exactly
/// (as the piercing of the fold's face is), so the QI carried along the edge agrees with the
/// QI counted at its far end. With the depths compared in f64 at the crossing it did not:
/// one QI inconsistency, and a hidden stretch drawn wrongly.
#[test]
fn a_crossing_at_a_flat_fold_is_decided_exactly() {
    let shot = beetle_fold();
    let view = shot.view().unwrap();
    let r = Appel { edges: ALL }.render(&view);
    assert_eq!(r.report.get("qi_inconsistencies"), Some(0), "{}", r.report);
    assert_eq!(r.report.get("negative_qi"), Some(0), "{}", r.report);
    assert!(
        r.report.get("crossings_in_front").unwrap() > 0,
        "{}",
        r.report
    );
}

/// Regression (the dense stacks of testkit, 200 big random triangles, here at 1e6 from the
/// origin, where the f32 grid puts a vertex 1e-15 off another triangle's plane inside its
/// image): whether a line pierces a face is decided exactly, ends included, so the QI
/// carried to that vertex along two of its edges agrees. With piercings within 1e-9 of a
/// line's ends left out, one edge carried a QI one too high (one inconsistency).
#[test]
fn piercings_at_a_line_end_are_decided_exactly() {
    for case in testkit::scenes::dense(96, 96) {
        let view = case.shot.view().unwrap();
        let r = Appel { edges: ALL }.render(&view);
        assert_eq!(
            r.report.get("qi_inconsistencies"),
            Some(0),
            "{}: {}",
            case.name,
            r.report
        );
        assert_eq!(r.report.get("negative_qi"), Some(0), "{}", case.name);
        assert_checks(&Appel { edges: ALL }, &case.shot, &case.name);
    }
}
