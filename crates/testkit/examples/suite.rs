//! List the scenes of the verification suite (the embedded models and the generated cases)
//! with their sizes and traits, as `cargo xtask verify` runs them.
//!
//! `cargo run -p realism-testkit --example suite -- [WIDTH] [HEIGHT]`

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let w: u32 = args.first().map_or(Ok(128), |s| s.parse())?;
    let h: u32 = args.get(1).map_or(Ok(96), |s| s.parse())?;
    for case in realism_testkit::scenes::suite(w, h) {
        let s = &case.shot.scene;
        let t = s.traits();
        println!(
            "{:24} {:6} faces {:7} triangles  closed {:5} oriented {:5}  degenerate {}",
            case.name,
            s.face_count(),
            s.triangles().len(),
            t.closed,
            t.oriented,
            t.degenerate_faces
        );
    }
    Ok(())
}
