//! The output of hidden-line methods: 2D segments in pixel coordinates with the edge and
//! faces they come from, each visible or hidden, and the [`HiddenLine`] trait.
//!
//! A method cuts every drawn edge (and every intersection line of interpenetrating faces)
//! at the points where its visibility changes and reports the pieces as [`LineSegment`]s.
//! [`VisibleLines::polylines`] joins pieces that meet end to end (bit-identical end points,
//! same visibility) into maximal polylines for drawing, O(s log s) for s segments, greedily
//! in segment order, so the result is deterministic.

use std::collections::HashMap;
use std::fmt;

use glam::DVec2;

use crate::method::{Domain, DomainError, Report};
use crate::view::View;

/// What a line is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LineKind {
    /// An edge of the welded mesh ([`crate::EdgeList`]).
    Edge,
    /// Where two faces interpenetrate.
    Intersection,
}

/// A piece of a line, drawn between two points of the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineSegment {
    /// Start, in pixel coordinates (y down).
    pub a: DVec2,
    /// End.
    pub b: DVec2,
    /// Edge index in [`crate::Scene::edges`] (for [`LineKind::Edge`]), or `u32::MAX`.
    pub edge: u32,
    /// The faces on each side (an edge's first two faces; the two faces of an intersection
    /// line); [`crate::BACKGROUND`] where there is none.
    pub faces: [u32; 2],
    /// Edge or intersection line.
    pub kind: LineKind,
    /// Visible, or hidden behind some face.
    pub visible: bool,
}

impl LineSegment {
    /// Length in pixels.
    #[must_use]
    pub fn length(&self) -> f64 {
        (self.b - self.a).length()
    }
}

/// The result of a hidden-line method over an image.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VisibleLines {
    /// Image width the coordinates refer to.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Every piece, visible and hidden.
    pub segments: Vec<LineSegment>,
}

impl VisibleLines {
    /// No lines, for an image of `width` x `height`.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            segments: Vec::new(),
        }
    }

    /// Total length of the visible (or hidden) pieces, in pixels.
    #[must_use]
    pub fn length(&self, visible: bool) -> f64 {
        self.segments
            .iter()
            .filter(|s| s.visible == visible)
            .map(LineSegment::length)
            .sum()
    }

    /// The visible (or hidden) pieces joined into maximal polylines: pieces whose end points
    /// are bit-identical are chained, walking forward from each unused piece in order.
    #[must_use]
    pub fn polylines(&self, visible: bool) -> Vec<Vec<DVec2>> {
        let segs: Vec<&LineSegment> = self
            .segments
            .iter()
            .filter(|s| s.visible == visible && s.a != s.b)
            .collect();
        let key = |p: DVec2| (p.x.to_bits(), p.y.to_bits());
        let mut at: HashMap<(u64, u64), Vec<usize>> = HashMap::new();
        for (i, s) in segs.iter().enumerate() {
            at.entry(key(s.a)).or_default().push(i);
            at.entry(key(s.b)).or_default().push(i);
        }
        let mut used = vec![false; segs.len()];
        let mut out = Vec::new();
        let extend = |line: &mut Vec<DVec2>, used: &mut Vec<bool>| {
            loop {
                let end = *line.last().expect("non-empty");
                let next = at
                    .get(&key(end))
                    .and_then(|c| c.iter().copied().find(|&j| !used[j]));
                let Some(j) = next else { break };
                used[j] = true;
                let s = segs[j];
                line.push(if s.a == end { s.b } else { s.a });
            }
        };
        for i in 0..segs.len() {
            if used[i] {
                continue;
            }
            used[i] = true;
            let mut line = vec![segs[i].a, segs[i].b];
            extend(&mut line, &mut used);
            line.reverse();
            extend(&mut line, &mut used);
            out.push(line);
        }
        out
    }
}

/// Lines and the report of the render that made them.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedLines {
    /// The result.
    pub lines: VisibleLines,
    /// Counters.
    pub report: Report,
}

/// A hidden-line method.
pub trait HiddenLine: Send + Sync {
    /// Stable name (DESIGN.md "Method names").
    fn name(&self) -> &'static str;
    /// Computes the visible and hidden pieces of the lines of `view`. Only exact inside
    /// [`HiddenLine::domain`].
    fn render(&self, view: &View<'_>) -> RenderedLines;
    /// Where the method is exact (default: everywhere).
    fn domain(&self) -> Domain {
        Domain::ANY
    }
    /// [`HiddenLine::render`] after checking the domain.
    fn render_checked(&self, view: &View<'_>) -> Result<RenderedLines, DomainError> {
        match self.domain().violation_in(view) {
            Some(requirement) => Err(DomainError {
                method: self.name(),
                requirement,
            }),
            None => Ok(self.render(view)),
        }
    }
}

impl fmt::Display for VisibleLines {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} segments, {:.1} px visible, {:.1} px hidden",
            self.segments.len(),
            self.length(true),
            self.length(false)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(a: (f64, f64), b: (f64, f64), visible: bool) -> LineSegment {
        LineSegment {
            a: DVec2::new(a.0, a.1),
            b: DVec2::new(b.0, b.1),
            edge: 0,
            faces: [0, crate::BACKGROUND],
            kind: LineKind::Edge,
            visible,
        }
    }

    #[test]
    fn pieces_join_into_maximal_polylines() {
        let lines = VisibleLines {
            width: 10,
            height: 10,
            segments: vec![
                seg((1.0, 1.0), (2.0, 1.0), true),
                seg((3.0, 1.0), (2.0, 1.0), true), // reversed piece of the same chain
                seg((0.0, 1.0), (1.0, 1.0), true),
                seg((3.0, 1.0), (4.0, 1.0), false), // hidden: another chain
                seg((7.0, 7.0), (8.0, 8.0), true),
            ],
        };
        let vis = lines.polylines(true);
        assert_eq!(vis.len(), 2);
        let long = vis
            .iter()
            .find(|l| l.len() == 4)
            .expect("chain of 3 pieces");
        let xs: Vec<f64> = long.iter().map(|p| p.x).collect();
        assert!(
            xs == [0.0, 1.0, 2.0, 3.0] || xs == [3.0, 2.0, 1.0, 0.0],
            "{xs:?}"
        );
        assert_eq!(lines.polylines(false).len(), 1);
        assert!((lines.length(true) - (3.0 + 2f64.sqrt())).abs() < 1e-12);
    }
}
