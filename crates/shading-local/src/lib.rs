//! The local illumination model and flat, Gouraud and Phong shading: the model `render`
//! uses, written as one function for `raytrace` and `radiosity` to call as well.
//!
//! - [`model`]: the model, one function of material, point, normal, eye and lights
//!   ([`LocalModel::evaluate`], with a hook for shadow rays): ambient, Lambert diffuse, Phong or Blinn-Phong specular,
//!   attenuation, emission, any number of point and directional lights, skipping what a scene
//!   does not need.
//! - [`spectrum`]: colour as 3 to 9 wavelength samples ([`Spectrum`], [`SpectralBasis`]);
//!   3 samples are RGB exactly.
//! - [`shade`]: flat, Gouraud and Phong shading of any visible set ([`Shader`]), screen-space
//!   (the seed's) or perspective-correct.
//! - [`shadow`]: shadows over any visible set ([`Shader::shade_shadowed`], [`Shadows`]): a
//!   shadow ray per light per pixel through the BVH, or the light's own O-buffer, whose
//!   transparent surfaces tint the shadow by their `d`.
//!
//! ```
//! use raster_core::HiddenSurface;
//! use shading_local::{ShadeOptions, Shader, Shading};
//!
//! let shot = testkit::scenes::cornell_box(32, 32);
//! let view = shot.view()?;
//! let vis = visibility_image::ZBuffer::default().render(&view).visible;
//! let shader = Shader::new(&shot.scene, ShadeOptions { shading: Shading::Phong, ..Default::default() })?;
//! let img = shader.shade(&view, &vis).image;
//! assert_eq!(img.as_slice().len(), 32 * 32);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod model;
pub mod shade;
pub mod shadow;
pub mod spectrum;

pub use model::{LocalModel, ModelOptions, Needs, SpecularModel, TermCounts, specular_power};
pub use shade::{
    Interpolation, STEP_BAND, ShadeOptions, Shaded, Shader, Shading, scanline_interpolate,
};
pub use shadow::{LightFactors, Shadows, light_factors};
pub use spectrum::{SampleCountError, SpectralBasis, Spectrum};

/// The shared vocabulary this crate's API speaks (scenes, cameras, views, visible sets),
/// re-exported so that depending on this crate alone is enough.
pub use raster_core;

/// Flat shading with the default model (RGB, Phong specular): the image of
/// [`Shader::shade`] with [`Shading::Flat`].
///
/// # Panics
/// Never: the default options are valid.
#[must_use]
pub fn flat(
    view: &raster_core::View<'_>,
    visible: &raster_core::VisibleSet,
) -> raster_core::Buffer<[f32; 3]> {
    Shader::new(view.scene(), ShadeOptions::default())
        .expect("3 samples are valid")
        .shade(view, visible)
        .image
}

/// The README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
