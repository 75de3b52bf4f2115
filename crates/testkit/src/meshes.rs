//! Procedural meshes: closed, consistently oriented (outward) boxes, prisms, subdivided
//! cubes and icospheres, added to a [`SceneBuilder`] with shared vertices.

use std::collections::HashMap;

use glam::Vec3;
use raster_core::SceneBuilder;

/// Adds an axis-aligned box as 6 outward quads; returns the first face id.
pub fn add_box(b: &mut SceneBuilder, lo: Vec3, hi: Vec3, material: u32) -> u32 {
    add_transformed_box(b, lo, hi, material, |p| p)
}

/// Adds a box whose corners are mapped by `f` (rotations, shears); returns the first face id.
pub fn add_transformed_box(
    b: &mut SceneBuilder,
    lo: Vec3,
    hi: Vec3,
    material: u32,
    f: impl Fn(Vec3) -> Vec3,
) -> u32 {
    let c: Vec<u32> = (0..8)
        .map(|i| {
            let p = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            b.position(f(p))
        })
        .collect();
    let quads = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let first = b.face_count() as u32;
    for q in quads {
        b.face(&q.map(|i| c[i]), material);
    }
    first
}

/// Adds a prism: the simple polygon `outline` in the (x, z) plane (counter-clockwise with x
/// to the right and z up; concave outlines allowed), extruded from `y0` to `y1 > y0`, as two
/// outline faces (never triangulated here) and one outward quad per side, with shared
/// vertices: closed and outward oriented. Returns the first face id.
pub fn add_prism(
    b: &mut SceneBuilder,
    outline: &[[f32; 2]],
    y0: f32,
    y1: f32,
    material: u32,
) -> u32 {
    let n = outline.len();
    let bottom: Vec<u32> = outline
        .iter()
        .map(|&[x, z]| b.position(Vec3::new(x, y0, z)))
        .collect();
    let top: Vec<u32> = outline
        .iter()
        .map(|&[x, z]| b.position(Vec3::new(x, y1, z)))
        .collect();
    let first = b.face_count() as u32;
    // Counter-clockwise in (x, z) is a normal along -y: the bottom as given, the top reversed.
    b.face(&bottom, material);
    b.face(&top.iter().rev().copied().collect::<Vec<u32>>(), material);
    for i in 0..n {
        let j = (i + 1) % n;
        b.face(&[bottom[i], top[i], top[j], bottom[j]], material);
    }
    first
}

/// Adds a cube `[-1, 1]^3` mapped by `f`, each side an `n x n` grid of triangle pairs with
/// shared vertices: closed and outward oriented. Returns the number of faces added.
pub fn add_grid_cube(b: &mut SceneBuilder, n: u32, material: u32, f: impl Fn(Vec3) -> Vec3) -> u32 {
    let mut ids: HashMap<[i32; 3], u32> = HashMap::new();
    let n = n as i32;
    let mut vid = |b: &mut SceneBuilder, k: [i32; 3]| {
        *ids.entry(k).or_insert_with(|| {
            let p = Vec3::new(k[0] as f32, k[1] as f32, k[2] as f32) * (2.0 / n as f32) - Vec3::ONE;
            b.position(f(p))
        })
    };
    let mut count = 0;
    // For each axis and side, (u, v) span the other two axes, ordered so normals point out.
    for axis in 0..3 {
        for side in [0, n] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let (u, v) = if side == n { (u, v) } else { (v, u) };
            for i in 0..n {
                for j in 0..n {
                    let mut corner = |di: i32, dj: i32| {
                        let mut k = [0; 3];
                        k[axis] = side;
                        k[u] = i + di;
                        k[v] = j + dj;
                        vid(b, k)
                    };
                    let (a, bb, c, d) = (corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1));
                    b.face(&[a, bb, c], material);
                    b.face(&[a, c, d], material);
                    count += 2;
                }
            }
        }
    }
    count
}

/// Adds an icosphere of radius 1 (subdivided `level` times) mapped by `f`: closed, outward.
/// Returns the number of faces added.
pub fn add_icosphere(
    b: &mut SceneBuilder,
    level: u32,
    material: u32,
    f: impl Fn(Vec3) -> Vec3,
) -> u32 {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut verts: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|v| Vec3::from(*v).normalize())
    .collect();
    let mut faces: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut mid: HashMap<(usize, usize), usize> = HashMap::new();
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, bb, c] in faces {
            let mut m = |x: usize, y: usize| {
                *mid.entry((x.min(y), x.max(y))).or_insert_with(|| {
                    verts.push(((verts[x] + verts[y]) / 2.0).normalize());
                    verts.len() - 1
                })
            };
            let (ab, bc, ca) = (m(a, bb), m(bb, c), m(c, a));
            next.extend([[a, ab, ca], [bb, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    let ids: Vec<u32> = verts.iter().map(|&v| b.position(f(v))).collect();
    for tri in &faces {
        b.face(&tri.map(|i| ids[i]), material);
    }
    faces.len() as u32
}
