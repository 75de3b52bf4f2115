//! Colour as wavelength samples: one spectrum type of 3 to 9 samples, and the conversions
//! between MTL's RGB and it.
//!
//! With 3 samples a spectrum *is* linear RGB: the samples are R, G and B, the conversions
//! are the identity, and every product of the model is the RGB product, exactly. With 4 to 9
//! samples the samples are the centres of equal bins over 380-720 nm; an RGB triple becomes
//! a spectrum by Smits' construction (Smits 1999, "An RGB-to-spectrum conversion for
//! reflectances": white plus one of cyan, magenta, yellow plus one of red, green, blue, from
//! his ten-bin basis spectra, interpolated at the sample wavelengths), and a spectrum
//! becomes RGB through the CIE 1931 2-degree colour matching functions (in the analytic
//! multi-lobe Gaussian fit of Wyman, Sloan and Shirley 2013) to XYZ, then linear sRGB (the
//! IEC 61966-2-1 matrix, D65), scaled per channel so that the constant spectrum 1 is RGB
//! (1, 1, 1) (to f32 rounding). Light intensities are converted with the same basis as reflectances;
//! products are taken per sample, so coloured lights on coloured surfaces differ (a little)
//! from the RGB product: that is what the samples are for. O(N) per conversion.

use glam::Vec3;

/// Fewest samples of a [`Spectrum`].
pub const MIN_SAMPLES: usize = 3;
/// Most samples of a [`Spectrum`].
pub const MAX_SAMPLES: usize = 9;

/// A spectrum of `n` samples (3 to 9); samples past `n` are zero, and every operation keeps
/// them zero (the operations run over all nine lanes, which vectorises).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(16))]
pub struct Spectrum {
    // Twelve lanes (three 4-wide vectors), the last ones always zero.
    s: [f32; LANES],
    n: u8,
}

/// Lanes of storage: [`MAX_SAMPLES`] rounded up to whole 4-wide vectors.
const LANES: usize = 12;

impl Spectrum {
    /// All samples `v`.
    ///
    /// # Panics
    /// When `n` is not in 3..=9.
    #[must_use]
    #[inline]
    pub fn splat(n: usize, v: f32) -> Self {
        assert!(
            (MIN_SAMPLES..=MAX_SAMPLES).contains(&n),
            "a spectrum has 3 to 9 samples"
        );
        let mut s = [0.0; LANES];
        s[..n].fill(v);
        Self { n: n as u8, s }
    }
    /// All samples zero.
    ///
    /// # Panics
    /// When `n` is not in 3..=9.
    #[must_use]
    #[inline]
    pub fn zero(n: usize) -> Self {
        Self::splat(n, 0.0)
    }
    /// From sample values (3 to 9 of them).
    ///
    /// # Panics
    /// When `values` has fewer than 3 or more than 9 entries.
    #[must_use]
    pub fn from_samples(values: &[f32]) -> Self {
        assert!(
            (MIN_SAMPLES..=MAX_SAMPLES).contains(&values.len()),
            "a spectrum has 3 to 9 samples"
        );
        let mut s = [0.0; LANES];
        s[..values.len()].copy_from_slice(values);
        Self {
            n: values.len() as u8,
            s,
        }
    }
    /// Number of samples.
    #[must_use]
    #[inline]
    pub fn len(&self) -> usize {
        self.n as usize
    }
    /// Never empty (at least 3 samples).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }
    /// The samples.
    #[must_use]
    #[inline]
    pub fn samples(&self) -> &[f32] {
        &self.s[..self.n as usize]
    }
    /// True when every sample is zero.
    #[must_use]
    #[inline]
    pub fn is_black(&self) -> bool {
        self.samples().iter().all(|&x| x == 0.0)
    }
    /// `self + a * b`, per sample.
    #[must_use]
    #[inline]
    pub fn mul_add_to(self, a: &Spectrum, b: &Spectrum) -> Spectrum {
        let mut r = self;
        for i in 0..LANES {
            r.s[i] += a.s[i] * b.s[i];
        }
        r
    }
    /// `self + a * k`, per sample.
    #[must_use]
    #[inline]
    pub fn add_scaled(self, a: &Spectrum, k: f32) -> Spectrum {
        let mut r = self;
        for i in 0..LANES {
            r.s[i] += a.s[i] * k;
        }
        r
    }
}

impl std::ops::Add for Spectrum {
    type Output = Spectrum;
    #[inline]
    fn add(self, o: Spectrum) -> Spectrum {
        let mut r = self;
        for i in 0..LANES {
            r.s[i] += o.s[i];
        }
        r
    }
}

impl std::ops::Mul for Spectrum {
    type Output = Spectrum;
    #[inline]
    fn mul(self, o: Spectrum) -> Spectrum {
        let mut r = self;
        for i in 0..LANES {
            r.s[i] *= o.s[i];
        }
        r
    }
}

impl std::ops::Mul<f32> for Spectrum {
    type Output = Spectrum;
    #[inline]
    fn mul(self, k: f32) -> Spectrum {
        let mut r = self;
        for i in 0..LANES {
            r.s[i] *= k;
        }
        r
    }
}

/// A sample count outside 3..=9.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("spectral samples: {0} is not in 3..=9")]
pub struct SampleCountError(pub usize);

/// The sampling of spectra and the conversions from and to RGB.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralBasis {
    n: usize,
    wavelengths: [f32; MAX_SAMPLES],
    // Smits' seven basis spectra at the sample wavelengths: white, cyan, magenta, yellow,
    // red, green, blue.
    basis: [[f32; MAX_SAMPLES]; 7],
    // Linear sRGB weight of each sample, white-balanced.
    to_rgb: [[f32; 3]; MAX_SAMPLES],
}

/// Smits' basis spectra (1999, table 1) at the centres of ten bins over 380-720 nm.
const SMITS: [[f32; 10]; 7] = [
    [
        1.0000, 1.0000, 0.9999, 0.9993, 0.9992, 0.9998, 1.0000, 1.0000, 1.0000, 1.0000,
    ],
    [
        0.9710, 0.9426, 1.0007, 1.0007, 1.0007, 1.0007, 0.1564, 0.0000, 0.0000, 0.0000,
    ],
    [
        1.0000, 1.0000, 0.9685, 0.2229, 0.0000, 0.0458, 0.8369, 1.0000, 1.0000, 0.9959,
    ],
    [
        0.0001, 0.0000, 0.1088, 0.6651, 1.0000, 1.0000, 0.9996, 0.9586, 0.9685, 0.9840,
    ],
    [
        0.1012, 0.0515, 0.0000, 0.0000, 0.0000, 0.0000, 0.8325, 1.0149, 1.0149, 1.0149,
    ],
    [
        0.0000, 0.0000, 0.0273, 0.7937, 1.0000, 0.9418, 0.1719, 0.0000, 0.0000, 0.0025,
    ],
    [
        1.0000, 1.0000, 0.8916, 0.3323, 0.0000, 0.0000, 0.0003, 0.0369, 0.0483, 0.0496,
    ],
];
const LAMBDA_MIN: f32 = 380.0;
const LAMBDA_MAX: f32 = 720.0;

/// A piecewise Gaussian with different widths left and right of its mean.
fn lobe(l: f32, mu: f32, s1: f32, s2: f32) -> f32 {
    let t = (l - mu) / if l < mu { s1 } else { s2 };
    (-0.5 * t * t).exp()
}

/// The CIE 1931 2-degree colour matching functions at wavelength `l` (nm), in the analytic
/// multi-lobe fit of Wyman, Sloan and Shirley 2013.
#[must_use]
pub fn cie_xyz(l: f32) -> Vec3 {
    Vec3::new(
        1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7)
            - 0.065 * lobe(l, 501.1, 20.4, 26.2),
        0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1),
        1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8),
    )
}

/// XYZ to linear sRGB (IEC 61966-2-1, D65).
fn xyz_to_srgb(c: Vec3) -> Vec3 {
    Vec3::new(
        3.240_454 * c.x - 1.537_139 * c.y - 0.498_531 * c.z,
        -0.969_266 * c.x + 1.876_011 * c.y + 0.041_556 * c.z,
        0.055_643 * c.x - 0.204_026 * c.y + 1.057_225 * c.z,
    )
}

impl SpectralBasis {
    /// Plain RGB: 3 samples, R, G, B; every conversion the identity.
    #[must_use]
    pub fn rgb() -> Self {
        let mut to_rgb = [[0.0; 3]; MAX_SAMPLES];
        for (i, w) in to_rgb.iter_mut().take(3).enumerate() {
            w[i] = 1.0;
        }
        Self {
            n: 3,
            wavelengths: [0.0; MAX_SAMPLES],
            basis: [[0.0; MAX_SAMPLES]; 7],
            to_rgb,
        }
    }

    /// `n` samples: 3 is [`SpectralBasis::rgb`]; 4 to 9 sample 380-720 nm.
    ///
    /// # Errors
    /// [`SampleCountError`] when `n` is outside 3 to 9.
    pub fn new(n: usize) -> Result<Self, SampleCountError> {
        if !(MIN_SAMPLES..=MAX_SAMPLES).contains(&n) {
            return Err(SampleCountError(n));
        }
        if n == 3 {
            return Ok(Self::rgb());
        }
        let width = (LAMBDA_MAX - LAMBDA_MIN) / n as f32;
        let mut wavelengths = [0.0; MAX_SAMPLES];
        for (i, w) in wavelengths.iter_mut().take(n).enumerate() {
            *w = LAMBDA_MIN + width * (i as f32 + 0.5);
        }
        // Smits' spectra at our wavelengths, by linear interpolation between his bin centres.
        let smits_width = (LAMBDA_MAX - LAMBDA_MIN) / 10.0;
        let mut basis = [[0.0; MAX_SAMPLES]; 7];
        for (k, row) in basis.iter_mut().enumerate() {
            for i in 0..n {
                let x = ((wavelengths[i] - LAMBDA_MIN) / smits_width - 0.5).clamp(0.0, 9.0);
                let j = (x.floor() as usize).min(8);
                let f = x - j as f32;
                row[i] = SMITS[k][j] * (1.0 - f) + SMITS[k][j + 1] * f;
            }
        }
        // RGB weight of each sample: matching functions times the bin width, to sRGB, then
        // balanced so that the constant spectrum 1 gives (1, 1, 1).
        let mut to_rgb = [[0.0; 3]; MAX_SAMPLES];
        let mut white = Vec3::ZERO;
        for i in 0..n {
            let c = xyz_to_srgb(cie_xyz(wavelengths[i]) * width);
            to_rgb[i] = c.to_array();
            white += c;
        }
        for w in to_rgb.iter_mut().take(n) {
            *w = (Vec3::from(*w) / white).to_array();
        }
        Ok(Self {
            n,
            wavelengths,
            basis,
            to_rgb,
        })
    }

    /// Number of samples.
    #[must_use]
    pub fn samples(&self) -> usize {
        self.n
    }

    /// The sample wavelengths in nm (empty meaning for 3 samples, which are R, G, B).
    #[must_use]
    pub fn wavelengths(&self) -> &[f32] {
        &self.wavelengths[..self.n]
    }

    /// The spectrum of an RGB triple (non-negative components).
    #[must_use]
    pub fn from_rgb(&self, rgb: Vec3) -> Spectrum {
        if self.n == 3 {
            return Spectrum::from_samples(&rgb.to_array());
        }
        let (r, g, b) = (rgb.x, rgb.y, rgb.z);
        let [white, cyan, magenta, yellow, red, green, blue] = &self.basis;
        let mut s = Spectrum::zero(self.n);
        let mut add = |basis: &[f32; MAX_SAMPLES], k: f32| {
            if k != 0.0 {
                for i in 0..self.n {
                    s.s[i] += basis[i] * k;
                }
            }
        };
        if r <= g && r <= b {
            add(white, r);
            if g <= b {
                add(cyan, g - r);
                add(blue, b - g);
            } else {
                add(cyan, b - r);
                add(green, g - b);
            }
        } else if g <= r && g <= b {
            add(white, g);
            if r <= b {
                add(magenta, r - g);
                add(blue, b - r);
            } else {
                add(magenta, b - g);
                add(red, r - b);
            }
        } else {
            add(white, b);
            if r <= g {
                add(yellow, r - b);
                add(green, g - r);
            } else {
                add(yellow, g - b);
                add(red, r - g);
            }
        }
        s
    }

    /// The linear RGB of a spectrum of this basis.
    #[must_use]
    #[inline]
    pub fn to_rgb(&self, s: &Spectrum) -> Vec3 {
        if self.n == 3 {
            return Vec3::new(s.s[0], s.s[1], s.s[2]);
        }
        let mut c = Vec3::ZERO;
        for i in 0..self.n {
            c += Vec3::from(self.to_rgb[i]) * s.s[i];
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_samples_are_rgb_exactly() {
        let b = SpectralBasis::new(3).unwrap();
        for rgb in [Vec3::new(0.3, 0.7, 0.1), Vec3::new(2.5, 0.0, 1e-7)] {
            let s = b.from_rgb(rgb);
            assert_eq!(s.samples(), &rgb.to_array());
            assert_eq!(b.to_rgb(&s), rgb);
            let t = b.from_rgb(Vec3::new(0.5, 0.25, 2.0));
            assert_eq!(b.to_rgb(&(s * t)), rgb * Vec3::new(0.5, 0.25, 2.0));
        }
        assert_eq!(SpectralBasis::new(2), Err(SampleCountError(2)));
        assert_eq!(SpectralBasis::new(10), Err(SampleCountError(10)));
    }

    #[test]
    fn spectra_round_trip_greys_exactly_and_colours_closely() {
        for n in 4..=9 {
            let b = SpectralBasis::new(n).unwrap();
            assert_eq!(b.samples(), n);
            // The constant spectrum 1 is white.
            let w = b.to_rgb(&Spectrum::splat(n, 1.0));
            assert!((w - Vec3::ONE).abs().max_element() < 1e-6, "{n}: {w}");
            // Greys round-trip to within Smits' white (0.9992..1.0).
            for g in [0.0, 0.18, 1.0, 3.0] {
                let c = b.to_rgb(&b.from_rgb(Vec3::splat(g)));
                assert!(
                    (c - Vec3::splat(g)).abs().max_element() <= 1e-3 * g.max(1.0),
                    "{n}: {c}"
                );
            }
            // Colours. Smits' rule: with the channels sorted lo <= mid <= hi, white times lo,
            // the two-channel colour of mid and hi (cyan, magenta or yellow) times mid - lo,
            // and hi's primary times hi - mid; to_rgb is linear, so the round trip is exactly
            // that combination of the basis spectra's own RGB, and its error is the same
            // combination of theirs: |c - rgb| <= sum_k coef_k |rgb(basis_k) - ideal_k|,
            // the ideal of each being its colour (white (1, 1, 1), cyan (0, 1, 1), ...).
            // The bound is what n samples of Smits' spectra allow, nothing looser.
            let ideal = [
                Vec3::ONE,
                Vec3::new(0.0, 1.0, 1.0),
                Vec3::new(1.0, 0.0, 1.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::X,
                Vec3::Y,
                Vec3::Z,
            ];
            let own: Vec<Vec3> = (0..7)
                .map(|k| b.to_rgb(&Spectrum::from_samples(&b.basis[k][..n])))
                .collect();
            for rgb in [
                Vec3::new(0.8, 0.1, 0.1),
                Vec3::new(0.1, 0.7, 0.2),
                Vec3::new(0.1, 0.2, 0.9),
                Vec3::new(0.6, 0.3, 0.45),
                Vec3::new(0.2, 0.5, 0.35),
                Vec3::new(0.7, 0.65, 0.05),
            ] {
                let mut order = [0usize, 1, 2];
                order.sort_by(|&i, &j| rgb[i].total_cmp(&rgb[j]));
                let [lo, mid, hi] = order;
                // Basis indices: 0 white, 1 cyan, 2 magenta, 3 yellow, 4 red, 5 green, 6 blue;
                // the two-channel colour lacks lo.
                let coef = [
                    (0, rgb[lo]),
                    (1 + lo, rgb[mid] - rgb[lo]),
                    (4 + hi, rgb[hi] - rgb[mid]),
                ];
                let combined: Vec3 = coef.iter().map(|&(k, a)| own[k] * a).sum();
                let bound: f32 = coef
                    .iter()
                    .map(|&(k, a)| a * (own[k] - ideal[k]).length())
                    .sum();
                let c = b.to_rgb(&b.from_rgb(rgb));
                assert!(
                    (c - combined).abs().max_element() <= 1e-6,
                    "{n}: {rgb} -> {c}, not {combined}"
                );
                assert!(
                    (c - rgb).length() <= bound * (1.0 + 1e-5) + 1e-6,
                    "{n}: {rgb} -> {c}, beyond {bound}"
                );
            }
        }
        // The matching functions peak where the CIE tables do.
        let peak = |k: usize| {
            (380..=720)
                .max_by(|&a, &b| cie_xyz(a as f32)[k].total_cmp(&cie_xyz(b as f32)[k]))
                .unwrap()
        };
        assert!((595..=605).contains(&peak(0)));
        assert!((550..=560).contains(&peak(1)));
        assert!((440..=450).contains(&peak(2)));
    }
}
