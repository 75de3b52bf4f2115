//! Fuzz target: the scene loader (TOML + OBJ + MTL) on arbitrary bytes must return a value
//! or an error naming a file, never panic. The input is split at the first two 0xFF bytes
//! into the three files.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use raster_io::{Memory, load_scene_from};

fuzz_target!(|data: &[u8]| {
    let mut parts = data.splitn(3, |&b| b == 0xFF);
    let toml = parts.next().unwrap_or_default();
    let obj = parts.next().unwrap_or_default();
    let mtl = parts.next().unwrap_or_default();
    let src = Memory::new().with("f/s.toml", toml).with("f/m.obj", obj).with("f/m.mtl", mtl);
    if let Err(e) = load_scene_from(&src, Path::new("f/s.toml")) {
        assert!(!e.message.is_empty());
    }
});
