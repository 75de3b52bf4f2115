//! Radiosity (Goral, Torrance, Greenberg and Battaile 1984; Cohen and Greenberg's hemicube,
//! 1985): patch meshing, form factors, solvers and Gouraud display.
//!
//! Arrives in a later issue; its quality knobs (mesh size, hemicube resolution, solver
//! iterations) will each get a run-time-against-error curve in `cargo xtask bench`.
