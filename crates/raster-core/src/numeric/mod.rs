//! Rounding bounds of floating-point arithmetic: `gamma(n)`, the bound on the relative
//! error of `n` successive roundings (Higham 2002; pbrt-v4's `gamma`), which the exact
//! filters of planes, boxes and the ray engine use.
//!
//! It also holds the arithmetic of counters: [`Tally`], and [`counters!`](crate::counters),
//! which declares a struct of counters with the `AddAssign` that sums it field by field
//! (bands, tiles and threads each count, and their counts are added in a fixed order, so the
//! totals never depend on the thread count).
//!
//! May import: nothing of the crate (the bottom layer).

/// `gamma(n) = n u / (1 - n u)` with `u` the f64 unit roundoff: the bound on the relative
/// error of `n` successive roundings (Higham 2002; pbrt's `gamma`).
#[must_use]
#[inline]
pub fn gamma(n: u32) -> f64 {
    let nu = f64::from(n) * f64::EPSILON * 0.5;
    nu / (1.0 - nu)
}

/// A counter field that merges with another of its kind: integers add, arrays add element
/// by element.
pub trait Tally {
    /// Adds `other` into `self`.
    fn tally(&mut self, other: Self);
}

macro_rules! tally_by_add {
    ($($t:ty),*) => {$(
        impl Tally for $t {
            #[inline]
            fn tally(&mut self, other: Self) {
                *self += other;
            }
        }
    )*};
}
tally_by_add!(u32, u64, usize, f64);

impl<T: Tally + Copy, const N: usize> Tally for [T; N] {
    #[inline]
    fn tally(&mut self, other: Self) {
        for (a, b) in self.iter_mut().zip(other) {
            a.tally(b);
        }
    }
}

/// Declares a struct of counters and its `AddAssign`, which [`Tally`]s every field: the one
/// definition of "adding two reports" for every counter struct of the workspace.
///
/// ```
/// raster_core::counters! {
///     /// What a pass did.
///     #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
///     pub struct Pass {
///         /// Pixels written.
///         pub pixels: u64,
///         /// Areas per level.
///         pub levels: [u64; 2],
///     }
/// }
/// let mut a = Pass { pixels: 1, levels: [1, 2] };
/// a += Pass { pixels: 2, levels: [10, 20] };
/// assert_eq!(a, Pass { pixels: 3, levels: [11, 22] });
/// ```
#[macro_export]
macro_rules! counters {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $($(#[$fmeta:meta])* $fvis:vis $field:ident : $ty:ty),* $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $($(#[$fmeta])* $fvis $field : $ty),*
        }

        impl ::core::ops::AddAssign for $name {
            #[inline]
            fn add_assign(&mut self, other: Self) {
                $($crate::numeric::Tally::tally(&mut self.$field, other.$field);)*
            }
        }
    };
}
