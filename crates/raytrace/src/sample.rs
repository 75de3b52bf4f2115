//! Sample positions inside a pixel: stratified (jittered) grids seeded per pixel by a hash,
//! so every pixel's samples are fixed by (seed, x, y, index) whatever the thread count or
//! tile order. One sample is the pixel centre exactly (CONVENTIONS.md), which keeps a
//! one-sample image on the visible set of ray casting. O(1) per sample.

/// SplitMix64 (Steele, Lea and Flood 2014): a 64-bit mix, the per-sample hash.
#[must_use]
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A number in `[0, 1)` from a hash (its top 53 bits).
#[must_use]
#[inline]
pub fn unit(h: u64) -> f64 {
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Columns and rows of the stratification grid for `n` samples: `gx = ceil(sqrt n)`,
/// `gy = ceil(n / gx)` (a square for square `n`; otherwise the last row is partial).
#[must_use]
pub fn strata(n: u32) -> (u32, u32) {
    let gx = (f64::from(n).sqrt().ceil() as u32).max(1);
    (gx, n.div_ceil(gx).max(1))
}

/// Sample `i` of `n` in pixel `(x, y)`, as an image position (pixel units, y down): the
/// centre for `n = 1`; otherwise a jittered point of stratum `(i mod gx, i div gx)`.
#[must_use]
#[inline]
pub fn position(seed: u64, x: u32, y: u32, i: u32, n: u32) -> (f64, f64) {
    if n <= 1 {
        return (f64::from(x) + 0.5, f64::from(y) + 0.5);
    }
    let (gx, gy) = strata(n);
    let h = mix64(seed ^ mix64((u64::from(y) << 32 | u64::from(x)) ^ (u64::from(i) << 48)));
    let (u, v) = (unit(h), unit(mix64(h)));
    let (cx, cy) = (i % gx, i / gx);
    (
        f64::from(x) + (f64::from(cx) + u) / f64::from(gx),
        f64::from(y) + (f64::from(cy) + v) / f64::from(gy),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_stratum_gets_one_sample_inside_the_pixel() {
        for n in [4u32, 9, 16, 5, 7] {
            let (gx, gy) = strata(n);
            assert!(gx * gy >= n && gx * (gy - 1) < n);
            let mut seen = vec![false; (gx * gy) as usize];
            for i in 0..n {
                let (px, py) = position(7, 3, 5, i, n);
                assert!((3.0..4.0).contains(&px) && (5.0..6.0).contains(&py));
                let c =
                    ((py - 5.0) * f64::from(gy)) as u32 * gx + ((px - 3.0) * f64::from(gx)) as u32;
                assert!(!seen[c as usize], "stratum {c} twice");
                seen[c as usize] = true;
            }
        }
        assert_eq!(position(1, 2, 3, 0, 1), (2.5, 3.5));
    }

    #[test]
    fn samples_depend_on_the_seed_and_the_pixel_only() {
        // Every sample of a block of pixels, drawn in row order on this thread, then again
        // in reverse order across a pool of threads, interleaved with another seed's draws:
        // the same positions, so nothing but (seed, x, y, i, n) decides one (no counter, no
        // per-thread generator, no dependence on what was drawn before).
        let keys: Vec<(u32, u32, u32)> = (0..5)
            .flat_map(|y| (0..6).flat_map(move |x| (0..16).map(move |i| (x, y, i))))
            .collect();
        let forward: Vec<(f64, f64)> = keys
            .iter()
            .map(|&(x, y, i)| position(9, x, y, i, 16))
            .collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let backward: Vec<(f64, f64)> = pool.install(|| {
            use rayon::prelude::*;
            keys.par_iter()
                .rev()
                .map(|&(x, y, i)| {
                    let _ = position(10, y, x, i, 16);
                    position(9, x, y, i, 16)
                })
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect()
        });
        let differ = forward
            .iter()
            .zip(&backward)
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(differ, 0, "{differ} of {} samples moved", keys.len());
        assert_ne!(position(9, 4, 4, 2, 16), position(10, 4, 4, 2, 16));
        assert_ne!(
            position(9, 4, 4, 2, 16).0 - 4.0,
            position(9, 5, 4, 2, 16).0 - 5.0
        );
    }
}
