//! How the edges of a mesh look in a view: boundary, non-manifold, silhouette (one face
//! facing the eye, the other away, decided exactly by [`View::facing`]), crease (dihedral
//! angle above a threshold), coplanar.
//!
//! O(E) for E edges after the view's facing (O(faces)). Ties: a face edge-on to the eye is
//! neither front nor back, so an edge between it and another face is no silhouette.

use crate::geom::predicates::Side;
use crate::scene::normals::face_normals;
use crate::scene::topology::{EdgeClass, EdgeList};
use crate::view::space::View;

impl EdgeList {
    /// How every edge looks in `view`: boundary, non-manifold, silhouette (one face facing
    /// the eye, the other away, decided exactly by [`View::facing`]), crease (dihedral
    /// angle above `crease_deg`), coplanar.
    #[must_use]
    pub fn classify(&self, view: &View<'_>, crease_deg: f64) -> Vec<EdgeClass> {
        let facing = view.facing();
        let normals = face_normals(view.scene());
        let threshold = crease_deg.to_radians();
        (0..self.edges().len() as u32)
            .map(|e| {
                let edge = &self.edges()[e as usize];
                let faces = self.faces(e);
                let silhouette = faces.len() == 2 && {
                    let (a, b) = (
                        facing[faces[0].face as usize],
                        facing[faces[1].face as usize],
                    );
                    // Faces wound the same way along the edge: one is flipped.
                    let b = if faces[0].forward == faces[1].forward {
                        b.flip()
                    } else {
                        b
                    };
                    (a == Side::Front && b == Side::Back) || (a == Side::Back && b == Side::Front)
                };
                EdgeClass {
                    boundary: edge.is_boundary(),
                    non_manifold: edge.is_non_manifold(),
                    silhouette,
                    crease: self
                        .dihedral_angle(e, &normals)
                        .is_some_and(|a| a > threshold),
                    coplanar: edge.coplanar,
                    degenerate: edge.degenerate,
                }
            })
            .collect()
    }
}
