//! Tests of the mesh analyses that need scenes built by the builder: the edge list
//! (boundary, non-manifold, coplanar, degenerate edges, orientation) and vertex normals.
//! They sit above the builder so that no analysis file imports it.

mod topology {
    use glam::Vec3;

    use crate::scene::builder::SceneBuilder;
    use crate::scene::topology::*;
    use crate::scene::world::Scene;

    #[test]
    fn edges_of_zero_area_faces_only_are_degenerate() {
        let mut b = SceneBuilder::new();
        let p = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [2.0, 2.0]]
            .map(|[x, y]| b.position(Vec3::new(x, y, 0.0)));
        b.face(&[p[0], p[1], p[2]], 0);
        // Collinear with the triangle's edge 1-2: zero area.
        let m = b.position(Vec3::new(0.5, 0.5, 0.0));
        b.face(&[p[1], m, p[2]], 0);
        b.face(&[p[1], p[2], p[3]], 0);
        let scene = b.build().unwrap();
        let e = scene.edges();
        let find = |a: u32, c: u32| {
            e.edges()
                .iter()
                .find(|x| x.vertices == [a.min(c), a.max(c)])
                .unwrap()
        };
        assert!(find(p[1], m).degenerate && find(m, p[2]).degenerate);
        // Shared with a face of positive area: not degenerate.
        assert!(!find(p[1], p[2]).degenerate && !find(p[0], p[1]).degenerate);
    }

    fn cube(split_top: bool) -> Scene {
        let mut b = SceneBuilder::new();
        let p: Vec<u32> = (0..8)
            .map(|i| {
                b.position(Vec3::new(
                    (i & 1) as f32,
                    ((i >> 1) & 1) as f32,
                    ((i >> 2) & 1) as f32,
                ))
            })
            .collect();
        // Outward, counter-clockwise seen from outside.
        let quads = [
            [0, 2, 3, 1], // z = 0
            [4, 5, 7, 6], // z = 1
            [0, 1, 5, 4], // y = 0
            [2, 6, 7, 3], // y = 1 (top)
            [0, 4, 6, 2], // x = 0
            [1, 3, 7, 5], // x = 1
        ];
        for (k, q) in quads.iter().enumerate() {
            if split_top && k == 3 {
                b.face(&[p[q[0]], p[q[1]], p[q[2]]], 0);
                b.face(&[p[q[0]], p[q[2]], p[q[3]]], 0);
            } else {
                b.face(&q.map(|i| p[i]), 0);
            }
        }
        b.build().unwrap()
    }

    #[test]
    fn closed_cube_has_every_edge_twice_and_is_oriented() {
        for split in [false, true] {
            let s = cube(split);
            let e = EdgeList::compute(&s);
            assert_eq!(e.len(), if split { 13 } else { 12 });
            assert!(e.edges().iter().all(|x| x.face_count() == 2));
            assert!(e.oriented());
            assert_eq!((e.boundary_count(), e.non_manifold_count()), (0, 0));
            let coplanar: Vec<_> = e.edges().iter().filter(|x| x.coplanar).collect();
            assert_eq!(coplanar.len(), usize::from(split), "the top's diagonal");
            let normals = crate::scene::normals::face_normals(&s);
            for i in 0..e.len() as u32 {
                let a = e.dihedral_angle(i, &normals).unwrap();
                let want = if e.get(i).coplanar {
                    0.0
                } else {
                    std::f64::consts::FRAC_PI_2
                };
                assert!((a - want).abs() < 1e-12, "edge {i}: {a}");
            }
            // Every face lists its edges, and each of them lists the face.
            for f in 0..s.face_count() as u32 {
                for &ed in e.face_edges(f) {
                    assert!(e.faces(ed).iter().any(|u| u.face == f));
                }
            }
        }
    }

    #[test]
    fn boundary_and_non_manifold_edges() {
        // Three triangles on one edge (a "book" of three pages), plus nothing else.
        let mut b = SceneBuilder::new();
        let a = b.position(Vec3::ZERO);
        let c = b.position(Vec3::Y);
        for x in [Vec3::X, Vec3::Z, -Vec3::X] {
            let p = b.position(x);
            b.face(&[a, c, p], 0);
        }
        let s = b.build().unwrap();
        let e = EdgeList::compute(&s);
        assert_eq!(e.len(), 7);
        assert_eq!(e.non_manifold_count(), 1);
        assert_eq!(e.boundary_count(), 6);
    }
}

mod normals {
    use glam::{DVec3, Vec3};

    use crate::scene::builder::SceneBuilder;
    use crate::scene::mesh::Mesh;
    use crate::scene::normals::*;
    use crate::scene::world::Scene;

    /// An octahedron refined `k` times by midpoint subdivision, projected on the unit
    /// sphere (a "geodesic" sphere built here, so the test has no dependency).
    fn sphere(k: u32) -> Scene {
        let mut tris: Vec<[DVec3; 3]> = Vec::new();
        let a = [
            DVec3::X,
            DVec3::Y,
            DVec3::Z,
            -DVec3::X,
            -DVec3::Y,
            -DVec3::Z,
        ];
        for (i, j, l) in [
            (0, 1, 2),
            (1, 3, 2),
            (3, 4, 2),
            (4, 0, 2),
            (1, 0, 5),
            (3, 1, 5),
            (4, 3, 5),
            (0, 4, 5),
        ] {
            tris.push([a[i], a[j], a[l]]);
        }
        for _ in 0..k {
            tris = tris
                .iter()
                .flat_map(|t| {
                    let m = |p: DVec3, q: DVec3| ((p + q) / 2.0).normalize();
                    let (ab, bc, ca) = (m(t[0], t[1]), m(t[1], t[2]), m(t[2], t[0]));
                    [[t[0], ab, ca], [ab, t[1], bc], [ca, bc, t[2]], [ab, bc, ca]]
                })
                .collect();
        }
        let mut b = SceneBuilder::new();
        for t in &tris {
            let v = t.map(|p| b.position(p.as_vec3()));
            b.face(&v, 0);
        }
        b.build().unwrap()
    }

    fn max_error(scene: &Mesh, n: &CornerNormals) -> f64 {
        let mut worst = 0.0f64;
        for f in 0..scene.face_count() as u32 {
            for (i, &v) in scene.face_vertices(f).iter().enumerate() {
                let exact = scene.positions()[v as usize].as_dvec3().normalize();
                let got = n.face(scene, f)[i].as_dvec3();
                worst = worst.max(got.angle_between(exact));
            }
        }
        worst
    }

    #[test]
    fn vertex_normals_of_a_sphere_converge_to_the_analytic_ones() {
        for w in [
            NormalWeighting::Average,
            NormalWeighting::Area,
            NormalWeighting::Angle,
        ] {
            let errs: Vec<f64> = (2..=5)
                .map(|k| {
                    let s = sphere(k);
                    max_error(
                        &s,
                        &CornerNormals::compute(&s, NormalSource::Vertex(w), None),
                    )
                })
                .collect();
            for pair in errs.windows(2) {
                assert!(pair[1] < pair[0] * 0.75, "{w:?}: {errs:?}");
            }
            assert!(errs[3] < 0.02, "{w:?}: {errs:?}");
            // Face normals are off by half a facet's angle at the vertices.
            let s = sphere(5);
            let flat = max_error(&s, &CornerNormals::compute(&s, NormalSource::Face, None));
            assert!(flat > errs[3] * 2.0, "{flat} vs {}", errs[3]);
        }
    }

    #[test]
    fn crease_keeps_a_cube_hard_and_obj_normals_are_kept() {
        let mut b = SceneBuilder::new();
        let p: Vec<u32> = (0..8)
            .map(|i| {
                b.position(Vec3::new(
                    (i & 1) as f32,
                    ((i >> 1) & 1) as f32,
                    ((i >> 2) & 1) as f32,
                ))
            })
            .collect();
        for q in [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ] {
            b.face(&q.map(|i| p[i]), 0);
        }
        let up = [Vec3::Y; 3];
        let tri = [
            b.position(Vec3::new(5.0, 0.0, 0.0)),
            b.position(Vec3::new(6.0, 0.0, 0.0)),
            b.position(Vec3::new(5.0, 0.0, 1.0)),
        ];
        b.face_with_normals(&tri, &up.map(|v| v * 2.0), 0);
        let s = b.build().unwrap();
        let faces = face_normals(&s);
        let creased =
            CornerNormals::compute(&s, NormalSource::Vertex(NormalWeighting::Angle), Some(30.0));
        for f in 0..6 {
            for n in creased.face(&s, f) {
                assert!((n.as_dvec3() - faces[f as usize]).length() < 1e-6);
            }
        }
        let smooth = CornerNormals::compute(&s, NormalSource::Vertex(NormalWeighting::Angle), None);
        let c = smooth.face(&s, 0)[0].as_dvec3();
        assert!((c - DVec3::splat(-1.0).normalize()).length() < 1e-6, "{c}");
        // OBJ normals: kept (normalised) where given, face normals elsewhere.
        let obj = CornerNormals::compute(&s, NormalSource::Obj, None);
        assert_eq!(obj.face(&s, 6), &[Vec3::Y; 3]);
        assert!((obj.face(&s, 0)[0].as_dvec3() - faces[0]).length() < 1e-6);
        assert!(s.obj_normals(0).is_none() && s.obj_normals(6).is_some());
    }
}
