//! Framebuffers: one generic grid of pixels for colour, depth and face ids, and a bit-packed
//! mask for front-to-back painting. Rows are stored top first (CONVENTIONS.md).

use rayon::prelude::*;

/// A `width` x `height` grid of pixels of one type.
pub trait Framebuffer {
    /// The pixel type.
    type Pixel: Copy;
    /// Width in pixels.
    fn width(&self) -> u32;
    /// Height in pixels.
    fn height(&self) -> u32;
    /// The pixel at `(x, y)`; panics when out of bounds (a caller bug, not bad input).
    fn get(&self, x: u32, y: u32) -> Self::Pixel;
    /// Sets the pixel at `(x, y)`.
    fn set(&mut self, x: u32, y: u32, p: Self::Pixel);
}

/// A dense buffer of `T`, row-major, top row first.
#[derive(Debug, Clone, PartialEq)]
pub struct Buffer<T> {
    width: u32,
    height: u32,
    data: Vec<T>,
}

impl<T: Copy> Buffer<T> {
    /// A buffer filled with `value`.
    #[must_use]
    pub fn new(width: u32, height: u32, value: T) -> Self {
        Self {
            width,
            height,
            data: vec![value; width as usize * height as usize],
        }
    }
    /// Wraps row-major data; None when its length is not `width * height`.
    #[must_use]
    pub fn from_vec(width: u32, height: u32, data: Vec<T>) -> Option<Self> {
        (data.len() == width as usize * height as usize).then_some(Self {
            width,
            height,
            data,
        })
    }
    /// All pixels, row-major.
    #[must_use]
    pub fn as_slice(&self) -> &[T] {
        &self.data
    }
    /// All pixels, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.data
    }
    /// Consumes the buffer, returning its data.
    #[must_use]
    pub fn into_vec(self) -> Vec<T> {
        self.data
    }
    /// Row `y`.
    #[must_use]
    pub fn row(&self, y: u32) -> &[T] {
        let w = self.width as usize;
        &self.data[y as usize * w..(y as usize + 1) * w]
    }
    /// Mutable rows, for serial loops.
    pub fn rows_mut(&mut self) -> std::slice::ChunksExactMut<'_, T> {
        self.data.chunks_exact_mut(self.width as usize)
    }
    /// A buffer computed pixel by pixel in parallel, `f(x, y)`: deterministic for any number
    /// of threads, since each pixel is computed on its own.
    pub fn par_from_fn(width: u32, height: u32, f: impl Fn(u32, u32) -> T + Sync + Send) -> Self
    where
        T: Send + Default,
    {
        let mut b = Self::new(width, height, T::default());
        b.data
            .par_chunks_mut(width as usize)
            .enumerate()
            .for_each(|(y, row)| {
                for (x, p) in row.iter_mut().enumerate() {
                    *p = f(x as u32, y as u32);
                }
            });
        b
    }
    /// Maps every pixel.
    #[must_use]
    pub fn map<U: Copy>(&self, f: impl Fn(T) -> U) -> Buffer<U> {
        Buffer {
            width: self.width,
            height: self.height,
            data: self.data.iter().map(|&p| f(p)).collect(),
        }
    }
}

impl<T: Copy> Framebuffer for Buffer<T> {
    type Pixel = T;
    fn width(&self) -> u32 {
        self.width
    }
    fn height(&self) -> u32 {
        self.height
    }
    fn get(&self, x: u32, y: u32) -> T {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) out of bounds"
        );
        self.data[y as usize * self.width as usize + x as usize]
    }
    fn set(&mut self, x: u32, y: u32, p: T) {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) out of bounds"
        );
        self.data[y as usize * self.width as usize + x as usize] = p;
    }
}

/// A 1-bit-per-pixel mask, bit-packed in u64 words (front-to-back painting, coverage).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MaskBuffer {
    width: u32,
    height: u32,
    words: Vec<u64>,
    // Number of set bits, kept as bits change.
    set: u64,
}

impl MaskBuffer {
    /// A mask with every bit clear.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        let n = (width as usize * height as usize).div_ceil(64);
        Self {
            width,
            height,
            words: vec![0; n],
            set: 0,
        }
    }
    fn index(&self, x: u32, y: u32) -> usize {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) out of bounds"
        );
        y as usize * self.width as usize + x as usize
    }
    /// Sets bit `(x, y)` and returns whether it was clear before.
    pub fn test_and_set(&mut self, x: u32, y: u32) -> bool {
        let i = self.index(x, y);
        let (w, b) = (i / 64, 1u64 << (i % 64));
        let was_clear = self.words[w] & b == 0;
        self.words[w] |= b;
        self.set += u64::from(was_clear);
        was_clear
    }
    /// Number of set bits (kept as bits change: O(1)).
    #[must_use]
    pub fn count(&self) -> u64 {
        self.set
    }
    /// True when every pixel is set (O(1)).
    #[must_use]
    pub fn is_full(&self) -> bool {
        self.set == u64::from(self.width) * u64::from(self.height)
    }
}

impl Framebuffer for MaskBuffer {
    type Pixel = bool;
    fn width(&self) -> u32 {
        self.width
    }
    fn height(&self) -> u32 {
        self.height
    }
    fn get(&self, x: u32, y: u32) -> bool {
        let i = self.index(x, y);
        self.words[i / 64] & (1 << (i % 64)) != 0
    }
    fn set(&mut self, x: u32, y: u32, p: bool) {
        let i = self.index(x, y);
        let bit = 1u64 << (i % 64);
        let was = self.words[i / 64] & bit != 0;
        if p {
            self.words[i / 64] |= bit;
        } else {
            self.words[i / 64] &= !bit;
        }
        self.set = self.set + u64::from(p) - u64::from(was);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffer_and_mask_round_trip() {
        let mut b = Buffer::new(3, 2, 0u32);
        b.set(2, 1, 7);
        assert_eq!(b.get(2, 1), 7);
        assert_eq!(b.row(1), &[0, 0, 7]);
        let p = Buffer::par_from_fn(5, 4, |x, y| x + 10 * y);
        assert_eq!(p.get(4, 3), 34);
        let mut m = MaskBuffer::new(10, 10);
        assert!(m.test_and_set(9, 9));
        assert!(!m.test_and_set(9, 9));
        assert!(m.get(9, 9) && !m.get(0, 0));
        m.set(9, 9, false);
        assert_eq!(m.count(), 0);
        // The running count agrees with the bits, and fullness is O(1).
        let mut small = MaskBuffer::new(3, 3);
        for i in 0..9 {
            assert!(!small.is_full());
            small.set(i % 3, i / 3, true);
            small.set(i % 3, i / 3, true);
        }
        assert!(small.is_full());
        let bits: u64 = (0..9).map(|i| u64::from(small.get(i % 3, i / 3))).sum();
        assert_eq!(small.count(), bits);
    }
}
