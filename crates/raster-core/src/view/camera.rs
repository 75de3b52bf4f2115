//! The camera of CONVENTIONS.md: a gluLookAt frame plus a perspective or orthographic projection.
//!
//! All camera arithmetic is f64. The world-to-view transform is applied relative to the eye
//! (`R (p - eye)` in f64), so a scene far from the origin renders like the same scene at it.

use glam::{DMat3, DVec3};

/// The projection of a [`Camera`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// gluPerspective: `fovy` is the full vertical field of view in degrees.
    Perspective {
        /// Vertical field of view, degrees, in (0, 180).
        fovy_deg: f64,
    },
    /// glOrtho: `height` is the full vertical extent of the view volume, world units.
    Orthographic {
        /// Vertical extent, world units, > 0.
        height: f64,
    },
}

/// Why a camera is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// A value is NaN or infinite.
    #[error("camera: {0} is not finite")]
    NonFinite(&'static str),
    /// A position is outside the range the methods guarantee exact results in.
    #[error(
        "camera: {what} coordinate {value:e} is outside the supported range (|x| <= {MAX_COORDINATE:.3e}, the f32 range of scene positions)"
    )]
    OutOfRange {
        /// Which value.
        what: &'static str,
        /// The coordinate.
        value: f64,
    },
    /// `eye == target`.
    #[error("camera: eye and target are the same point")]
    EyeIsTarget,
    /// `up` is zero or parallel to the view direction.
    #[error("camera: up is zero or parallel to the view direction")]
    BadUp,
    /// `near`/`far` out of order or out of range.
    #[error(
        "camera: need 0 < near < far (orthographic: 0 <= near < far), got near = {near}, far = {far}"
    )]
    BadRange {
        /// Near plane.
        near: f64,
        /// Far plane.
        far: f64,
    },
    /// Field of view or height out of range.
    #[error("camera: {0}")]
    BadProjection(String),
}

/// The largest coordinate magnitude of a camera's eye and target: the f32 range, which
/// every scene position lies in. Inside it all the arithmetic that follows (f64, relative to
/// the eye) stays far from overflow: view-space coordinates stay below about 1.2e39, their
/// cubes below about 2e117.
pub const MAX_COORDINATE: f64 = f32::MAX as f64;

/// A look-at camera with near and far planes (`far` may be infinite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    eye: DVec3,
    target: DVec3,
    up: DVec3,
    projection: Projection,
    near: f64,
    far: f64,
    rotation: DMat3,
}

impl Camera {
    /// A validated camera.
    ///
    /// # Errors
    /// [`CameraError`]: a vector that is not finite, the eye equal to the target, `up` zero or
    /// parallel to the view direction, a field of view or orthographic height out of range, or
    /// not `0 < near < far` (`far` may be infinite).
    pub fn new(
        eye: DVec3,
        target: DVec3,
        up: DVec3,
        projection: Projection,
        near: f64,
        far: f64,
    ) -> Result<Self, CameraError> {
        for (name, v) in [("eye", eye), ("target", target), ("up", up)] {
            if !v.is_finite() {
                return Err(CameraError::NonFinite(name));
            }
        }
        for (what, v) in [("eye", eye), ("target", target)] {
            if let Some(&value) = v.to_array().iter().find(|c| c.abs() > MAX_COORDINATE) {
                return Err(CameraError::OutOfRange { what, value });
            }
        }
        // near finite; far finite or +inf (an infinite far plane).
        if !near.is_finite() || far.is_nan() || far == f64::NEG_INFINITY {
            return Err(CameraError::NonFinite("near/far"));
        }
        let ortho = matches!(projection, Projection::Orthographic { .. });
        if !(near < far && (near > 0.0 || (ortho && near >= 0.0))) {
            return Err(CameraError::BadRange { near, far });
        }
        match projection {
            Projection::Perspective { fovy_deg } => {
                if !(fovy_deg > 0.0 && fovy_deg < 180.0) {
                    return Err(CameraError::BadProjection(format!(
                        "fovy must be in (0, 180) degrees, got {fovy_deg}"
                    )));
                }
            }
            Projection::Orthographic { height } => {
                if !(height > 0.0 && height.is_finite()) {
                    return Err(CameraError::BadProjection(format!(
                        "orthographic height must be > 0, got {height}"
                    )));
                }
            }
        }
        let f = target - eye;
        if f.length_squared() == 0.0 {
            return Err(CameraError::EyeIsTarget);
        }
        let f = f.normalize();
        let s = f.cross(up.try_normalize().ok_or(CameraError::BadUp)?);
        let s = s.try_normalize().ok_or(CameraError::BadUp)?;
        let u = s.cross(f);
        // Rows s, u, -f: view = R (p - eye).
        let rotation = DMat3::from_cols(s, u, -f).transpose();
        Ok(Self {
            eye,
            target,
            up,
            projection,
            near,
            far,
            rotation,
        })
    }
    /// Eye position.
    #[must_use]
    pub fn eye(&self) -> DVec3 {
        self.eye
    }
    /// Look-at target.
    #[must_use]
    pub fn target(&self) -> DVec3 {
        self.target
    }
    /// Up vector as given.
    #[must_use]
    pub fn up(&self) -> DVec3 {
        self.up
    }
    /// Projection.
    #[must_use]
    pub fn projection(&self) -> Projection {
        self.projection
    }
    /// Near plane (view depth).
    #[must_use]
    pub fn near(&self) -> f64 {
        self.near
    }
    /// Far plane (view depth); `f64::INFINITY` for an infinite far plane.
    #[must_use]
    pub fn far(&self) -> f64 {
        self.far
    }
    /// True for a perspective camera.
    #[must_use]
    pub fn is_perspective(&self) -> bool {
        matches!(self.projection, Projection::Perspective { .. })
    }
    /// World point to view space (camera at the origin looking down -z), in f64, eye-relative.
    #[must_use]
    pub fn to_view(&self, p: DVec3) -> DVec3 {
        self.rotation * (p - self.eye)
    }
    /// World-space direction to view space.
    #[must_use]
    pub fn dir_to_view(&self, d: DVec3) -> DVec3 {
        self.rotation * d
    }
    /// View-space direction back to world space.
    #[must_use]
    pub fn dir_to_world(&self, d: DVec3) -> DVec3 {
        self.rotation.transpose() * d
    }
    /// `(hx, hy)`: the view-space x, y of NDC (1, 1) at depth 1 (perspective) or absolute
    /// (orthographic), for an image of the given aspect ratio.
    #[must_use]
    pub fn half_extent(&self, aspect: f64) -> (f64, f64) {
        match self.projection {
            Projection::Perspective { fovy_deg } => {
                let ty = (fovy_deg.to_radians() / 2.0).tan();
                (ty * aspect, ty)
            }
            Projection::Orthographic { height } => (height / 2.0 * aspect, height / 2.0),
        }
    }
    /// The same camera with another near and far plane.
    ///
    /// # Errors
    /// [`CameraError`] as [`Camera::new`] gives it for the new range (`0 < near < far`).
    pub fn with_range(&self, near: f64, far: f64) -> Result<Self, CameraError> {
        Self::new(self.eye, self.target, self.up, self.projection, near, far)
    }
    /// The same camera moved by `offset` (eye and target).
    ///
    /// # Errors
    /// [`CameraError`] when the moved eye or target is not finite.
    pub fn translated(&self, offset: DVec3) -> Result<Self, CameraError> {
        Self::new(
            self.eye + offset,
            self.target + offset,
            self.up,
            self.projection,
            self.near,
            self.far,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_down_minus_z() {
        let c = Camera::new(
            DVec3::new(0.0, 0.0, 5.0),
            DVec3::ZERO,
            DVec3::Y,
            Projection::Perspective { fovy_deg: 90.0 },
            1.0,
            10.0,
        )
        .unwrap();
        assert_eq!(c.to_view(DVec3::ZERO), DVec3::new(0.0, 0.0, -5.0));
        assert_eq!(
            c.to_view(DVec3::new(1.0, 2.0, 5.0)),
            DVec3::new(1.0, 2.0, 0.0)
        );
        let (hx, hy) = c.half_extent(2.0);
        assert!((hy - 1.0).abs() < 1e-15 && (hx - 2.0).abs() < 1e-15);
    }

    #[test]
    fn invalid_cameras_are_errors() {
        let p = Projection::Perspective { fovy_deg: 40.0 };
        let e = DVec3::new(0.0, 0.0, 5.0);
        assert_eq!(
            Camera::new(e, e, DVec3::Y, p, 1.0, 2.0),
            Err(CameraError::EyeIsTarget)
        );
        assert_eq!(
            Camera::new(e, DVec3::ZERO, DVec3::Z, p, 1.0, 2.0),
            Err(CameraError::BadUp)
        );
        assert!(matches!(
            Camera::new(e, DVec3::ZERO, DVec3::Y, p, 0.0, 2.0),
            Err(CameraError::BadRange { .. })
        ));
        // An infinite far plane is a far plane; NaN and -inf are not.
        assert!(Camera::new(e, DVec3::ZERO, DVec3::Y, p, 1e-6, f64::INFINITY).is_ok());
        assert!(Camera::new(e, DVec3::ZERO, DVec3::Y, p, 1.0, f64::NAN).is_err());
        assert!(Camera::new(e, DVec3::ZERO, DVec3::Y, p, f64::INFINITY, f64::INFINITY).is_err());
        // Positions beyond the f32 range are refused.
        assert!(matches!(
            Camera::new(
                DVec3::new(1e39, 0.0, 0.0),
                DVec3::ZERO,
                DVec3::Y,
                p,
                1.0,
                2.0
            ),
            Err(CameraError::OutOfRange { what: "eye", .. })
        ));
        assert!(
            Camera::new(
                DVec3::new(3e38, 0.0, 0.0),
                DVec3::ZERO,
                DVec3::Y,
                p,
                1.0,
                2.0
            )
            .is_ok()
        );
        assert!(matches!(
            Camera::new(
                e,
                DVec3::ZERO,
                DVec3::Y,
                Projection::Perspective { fovy_deg: 180.0 },
                1.0,
                2.0
            ),
            Err(CameraError::BadProjection(_))
        ));
    }
}
