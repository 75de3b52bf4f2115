//! The shared polygon, edge, normal and surface layer of raster-core, checked on the verify
//! suite against independent answers: polygons cover exactly the pixels their triangles
//! cover, split pieces cover each centre once, closed meshes have every edge twice,
//! silhouettes bound the visible set, and attached barycentrics give back the depth.

use glam::{DVec2, DVec3};
use raster_core::visible::{EDGE_TOLERANCE_PX, edge_distance};
use raster_core::{
    BACKGROUND, ClipScratch, Framebuffer, HiddenSurface, Plane, RasterPolygon, Split, View,
};
use visibility_image::{RayCast, ZBuffer};

fn suite() -> Vec<testkit::scenes::Case> {
    testkit::scenes::suite(96, 80)
}

/// Per face, the pixels whose centres its raster triangles cover (in the z-buffer's set-up).
fn triangle_coverage(view: &View<'_>) -> Vec<Vec<(u32, u32)>> {
    let mut cov = vec![Vec::new(); view.scene().face_count()];
    let (tris, _) = view.raster_triangles();
    for t in &tris {
        t.for_each_pixel(0, view.height(), |x, y| cov[t.face as usize].push((x, y)));
    }
    cov
}

#[test]
fn polygons_cover_exactly_the_pixels_their_triangles_cover() {
    let mut checked = 0u64;
    for case in suite() {
        let view = case.shot.view().unwrap();
        let (w, h) = (view.width(), view.height());
        // Per face: pixels from its triangles, and pixels from its polygons.
        let nf = view.scene().face_count();
        let from_tris = triangle_coverage(&view);
        let mut from_polys = vec![Vec::new(); nf];
        for sp in view.screen_polygons() {
            if let Some(r) = RasterPolygon::from_screen(&sp, w, h) {
                r.for_each_pixel(0, h, |x, y| from_polys[sp.face as usize].push((x, y)));
            }
        }
        for f in 0..nf {
            let (mut a, mut b) = (from_tris[f].clone(), from_polys[f].clone());
            a.sort_unstable();
            b.sort_unstable();
            if a == b {
                checked += a.len() as u64;
                continue;
            }
            // Where clipping cut the face, the triangles' clip vertices differ from the
            // polygon's by rounding: only centres at the face's edges may differ.
            let mut diff: Vec<(u32, u32)> = a.iter().filter(|p| !b.contains(p)).copied().collect();
            diff.extend(b.iter().filter(|p| !a.contains(p)));
            for (x, y) in diff {
                let p = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
                let d = edge_distance(&view, f as u32, p);
                assert!(
                    d <= EDGE_TOLERANCE_PX,
                    "{}: face {f} pixel ({x}, {y}) differs, {d} px from its edges",
                    case.name
                );
            }
        }
    }
    assert!(checked > 20_000, "{checked}");
}

#[test]
fn split_pieces_cover_each_centre_of_the_face_once() {
    for case in suite() {
        let view = case.shot.view().unwrap();
        let (w, h) = (view.width(), view.height());
        let mut scratch = ClipScratch::default();
        // Cut every polygon by the plane through the view axis at 30 degrees.
        let through = [
            DVec3::ZERO,
            DVec3::new(0.0, 0.0, -1.0),
            DVec3::new(0.5f64.sqrt(), 0.75f64.sqrt(), -1.0),
        ];
        let cut = Plane::from_points(&through).unwrap();
        let (mut spanning, mut straddling) = (0, 0);
        for poly in view.polygons() {
            let Some(whole) = view.screen_polygon(&poly, &mut scratch) else {
                continue;
            };
            // Independently: the polygon has corners strictly on both sides of the plane
            // through those three points (exact orient3d).
            let signs: Vec<f64> = poly
                .points
                .iter()
                .map(|&p| {
                    raster_core::predicates::orient3d(through[0], through[1], through[2], p)
                        .signum()
                })
                .filter(|&o| o != 0.0)
                .collect();
            if signs.contains(&1.0) && signs.contains(&-1.0) {
                straddling += 1;
            }
            let fill = |sp: &raster_core::ScreenPolygon| {
                let mut v = Vec::new();
                if let Some(r) = RasterPolygon::from_screen(sp, w, h) {
                    r.for_each_pixel(0, h, |x, y| v.push((x, y)));
                }
                v
            };
            let mut want = fill(&whole);
            let mut got = Vec::new();
            match poly.split(&cut) {
                Split::Spanning { front, back } => {
                    spanning += 1;
                    for piece in front.iter().chain(back.iter()) {
                        assert_eq!(piece.face, poly.face);
                        if let Some(sp) = view.screen_polygon(piece, &mut scratch) {
                            got.extend(fill(&sp));
                        }
                    }
                }
                _ => got = want.clone(),
            }
            want.sort_unstable();
            got.sort_unstable();
            // Each centre at most once.
            let before = got.len();
            got.dedup();
            assert_eq!(before, got.len(), "{}: a centre covered twice", case.name);
            // The same centres but at the face's own edges (split points move the outline
            // by rounding only).
            for &(x, y) in want.iter().filter(|p| got.binary_search(p).is_err()) {
                let p = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
                assert!(
                    edge_distance(&view, poly.face, p) <= EDGE_TOLERANCE_PX,
                    "{}: face {} lost pixel ({x}, {y})",
                    case.name,
                    poly.face
                );
            }
        }
        // Split spans exactly the polygons that straddle the plane, and every scene of the
        // suite has one (the plane holds the view axis, so it crosses the image centre, and
        // each scene has faces across it): no case checks nothing.
        assert_eq!(spanning, straddling, "{}", case.name);
        assert!(spanning > 0, "{}: no polygon split", case.name);
    }
}

#[test]
fn closed_meshes_have_every_edge_twice_and_silhouettes_bound_the_visible_set() {
    let mut closed_cases = 0;
    for case in suite() {
        let scene = &case.shot.scene;
        let edges = scene.edges();
        let traits = scene.traits();
        if traits.closed {
            assert!(
                edges.edges().iter().all(|e| e.face_count() == 2),
                "{}",
                case.name
            );
            assert_eq!(edges.boundary_count(), 0);
        }
        assert_eq!(edges.boundary_count(), traits.boundary_edges);
        // Silhouette edges of closed outward objects lie on a boundary of the visible set:
        // a point beside the middle of a visible silhouette edge, off the object, shows
        // another face or the background.
        if !(traits.closed && traits.outward_objects.iter().all(|&o| o)) {
            continue;
        }
        closed_cases += 1;
        let view = case.shot.view().unwrap();
        let vis = ZBuffer::default().render(&view).visible;
        let classes = edges.classify(&view, 30.0);
        let vp = view.view_positions();
        let mut checked = 0;
        for (e, c) in classes.iter().enumerate() {
            if !c.silhouette {
                continue;
            }
            let [a, b] = edges
                .get(e as u32)
                .vertices
                .map(|i| view.project(vp[i as usize]));
            let m = (a + b) / 2.0;
            let (x, y) = (m.x.floor(), m.y.floor());
            if x < 1.0
                || y < 1.0
                || x >= f64::from(view.width() - 1)
                || y >= f64::from(view.height() - 1)
            {
                continue;
            }
            let faces: Vec<u32> = edges.faces(e as u32).iter().map(|u| u.face).collect();
            // The 3x3 neighbourhood sees at least one of the edge's faces and something else.
            let mut own = false;
            let mut other = false;
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let id = vis
                        .ids()
                        .get((x + f64::from(dx)) as u32, (y + f64::from(dy)) as u32);
                    if faces.contains(&id) {
                        own = true;
                    } else {
                        other = true;
                    }
                }
            }
            if own {
                assert!(
                    other,
                    "{}: silhouette edge {e} inside one surface",
                    case.name
                );
                checked += 1;
            }
        }
        // Every closed, outward scene of the suite is in view with its outline unhidden
        // somewhere (no other object covers the whole outline), so each checks some edge.
        assert!(checked > 0, "{}: no silhouette edge checked", case.name);
    }
    assert!(closed_cases > 0, "no closed, outward scene in the suite");
}

#[test]
fn attached_barycentrics_give_back_the_depth() {
    for case in suite() {
        let view = case.shot.view().unwrap();
        for method in [&ZBuffer::default() as &dyn HiddenSurface, &RayCast] {
            let mut vis = method.render(&view).visible;
            assert!(
                vis.triangles().is_some(),
                "{} provides triangles",
                method.name()
            );
            // Searching for the triangle agrees with the one the method knew, face by face.
            let mut searched =
                raster_core::VisibleSet::from_parts(vis.ids().clone(), vis.depth().clone())
                    .unwrap();
            searched.attach_surface(&view);
            vis.attach_surface(&view);
            let tf = view.scene().triangle_faces();
            for y in 0..view.height() {
                for x in 0..view.width() {
                    let id = vis.ids().get(x, y);
                    let Some((t, b)) = vis.surface_at(x, y) else {
                        assert_eq!(id, BACKGROUND);
                        continue;
                    };
                    assert_eq!(tf[t as usize], id);
                    let (t2, _) = searched.surface_at(x, y).unwrap();
                    assert_eq!(tf[t2 as usize], id);
                    // The barycentric point lies on the pixel ray at the stored depth.
                    let v = view.triangle(t);
                    let p =
                        v[0] * f64::from(b[0]) + v[1] * f64::from(b[1]) + v[2] * f64::from(b[2]);
                    let d = f64::from(vis.depth().get(x, y));
                    assert!(
                        (-p.z - d).abs() <= 1e-4 * d.abs().max(1.0),
                        "{}: {} vs {d}",
                        case.name,
                        -p.z
                    );
                }
            }
        }
    }
}
