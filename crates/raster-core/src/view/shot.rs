//! [`Shot`]: a scene with a camera and an image size, everything one render needs.

use crate::scene::world::Scene;
use crate::view::camera::Camera;
use crate::view::space::{View, ViewError};

/// A scene with a camera and an image size: everything one render needs.
#[derive(Debug, Clone)]
pub struct Shot {
    /// The scene.
    pub scene: Scene,
    /// The camera.
    pub camera: Camera,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
}

impl Shot {
    /// Prepares the view of this shot.
    ///
    /// # Errors
    /// [`ViewError`] when the image size is zero or over the caps
    /// ([`crate::view::MAX_DIMENSION`], [`crate::view::MAX_PIXELS`]).
    pub fn view(&self) -> Result<View<'_>, ViewError> {
        View::new(&self.scene, &self.camera, self.width, self.height)
    }
}
