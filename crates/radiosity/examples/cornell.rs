//! Solve the Cornell box by radiosity (Delaunay patches, hemicube form factors,
//! Gauss-Seidel) and display the solution from the scene's camera.
//!
//! `cargo run --release -p radiosity --example cornell -- [OUT.png|OUT.exr] [MAX_PATCH_AREA]`

use std::path::Path;

use radiosity::{MeshOptions, Options, Solution};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args.first().map_or("cornell_radiosity.png", String::as_str);
    let max_area: f64 = args.get(1).map_or(Ok(5000.0), |s| s.parse())?;
    let shot = testkit::scenes::cornell_box(320, 320);
    let options = Options {
        mesh: MeshOptions {
            max_area,
            ..Default::default()
        },
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let solution = Solution::solve(&shot.scene, &options)?;
    println!(
        "{} patches solved in {:.0} ms, residual {:.2e}",
        solution.mesh.patches.len(),
        t.elapsed().as_secs_f64() * 1e3,
        solution.residual
    );
    let image = solution.render(&shot.camera, shot.width, shot.height)?;
    raster_io::write_image(Path::new(out), &image)?;
    println!("wrote {out}");
    Ok(())
}
