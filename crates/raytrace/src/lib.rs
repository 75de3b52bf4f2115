//! Whitted ray tracing (1980): shadows, reflection, refraction and adaptive depth, on
//! raster-core's watertight ray queries and shading-local's illumination model.
//!
//! Arrives in a later issue. Scene traits decide once what may be skipped: no shadow rays
//! without lights, no refraction rays without transmissive materials.
