//! The hidden-surface method interface: a stable name, a declared domain, and a render from a
//! prepared [`View`] to a [`VisibleSet`] with a report of counters.

use std::fmt;

use crate::method::visible::VisibleSet;
use crate::scene::world::Scene;
use crate::view::space::View;

/// Something a scene must satisfy for a method to be exact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Requirement {
    /// No two faces intersect ([`crate::Intersections`]).
    NoIntersectingFaces,
    /// Every object is a closed, consistently oriented mesh.
    ClosedOrientedObjects,
    /// Every face is planar (within 1e-6 of its size).
    PlanarFaces,
    /// The view has a finite far plane, or is a perspective view (an orthographic view with
    /// an infinite far plane has no finite depth range to quantise).
    FiniteOrthographicRange,
    /// The scene has a boolean operation ([`crate::Csg`]) of two closed, outward objects.
    CsgOfClosedObjects,
    /// Every object is convex ([`Scene::convex_objects`]: to within 1e-6 of its size).
    ConvexObjects,
    /// The scene has exactly one object.
    SingleObject,
    /// Every vertex lies at or beyond the near plane (nothing is cut by it).
    BeyondNearPlane,
    /// The scene's faces fall into clusters that planes separate (Schumacker's list
    /// priority). Only the method that needs it can tell, by trying: [`Domain::violation`]
    /// does not check it, the method's [`HiddenSurface::violation`] does.
    SeparableClusters,
}

impl fmt::Display for Requirement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Requirement::NoIntersectingFaces => "no intersecting faces",
            Requirement::ClosedOrientedObjects => "closed, consistently oriented objects",
            Requirement::PlanarFaces => "planar faces",
            Requirement::FiniteOrthographicRange => "a finite far plane (in an orthographic view)",
            Requirement::CsgOfClosedObjects => "a boolean operation of two closed, outward objects",
            Requirement::SeparableClusters => "faces in clusters that planes separate",
            Requirement::ConvexObjects => "convex objects",
            Requirement::SingleObject => "a single object",
            Requirement::BeyondNearPlane => "every vertex at or beyond the near plane",
        })
    }
}

/// Where a method is exact: every requirement must hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Domain(pub &'static [Requirement]);

impl Domain {
    /// Exact on every scene.
    pub const ANY: Domain = Domain(&[]);

    /// The first requirement on the scene that `scene` fails, if any (requirements on the
    /// view are not checked: see [`Domain::violation_in`]).
    #[must_use]
    pub fn violation(&self, scene: &Scene) -> Option<Requirement> {
        self.0.iter().copied().find(|r| match r {
            Requirement::NoIntersectingFaces => !scene.intersections().none(),
            Requirement::ClosedOrientedObjects => !scene.traits().closed_objects.iter().all(|&c| c),
            Requirement::PlanarFaces => scene.traits().non_planar_faces > 0,
            Requirement::FiniteOrthographicRange
            | Requirement::SeparableClusters
            | Requirement::BeyondNearPlane => false,
            Requirement::ConvexObjects => !scene.convex_objects().iter().all(|&c| c),
            Requirement::SingleObject => scene.objects().len() != 1,
            Requirement::CsgOfClosedObjects => scene.csg().is_none_or(|c| {
                let t = scene.traits();
                !(t.outward_objects[c.a as usize] && t.outward_objects[c.b as usize])
            }),
        })
    }

    /// The first requirement `view` (its scene and its camera) fails, if any.
    #[must_use]
    pub fn violation_in(&self, view: &View<'_>) -> Option<Requirement> {
        let cam = view.camera();
        self.0
            .iter()
            .copied()
            .find(|r| match r {
                Requirement::FiniteOrthographicRange => {
                    !cam.is_perspective() && !cam.far().is_finite()
                }
                Requirement::BeyondNearPlane => {
                    view.view_positions().iter().any(|p| -p.z < cam.near())
                }
                _ => false,
            })
            .or_else(|| self.violation(view.scene()))
    }
}

/// A method was asked to render a scene outside its domain.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("method `{method}` is exact only for views with {requirement}, and this one has not")]
pub struct DomainError {
    /// The method's name.
    pub method: &'static str,
    /// The failed requirement.
    pub requirement: Requirement,
}

/// Counters a method reports next to its result (pbrt's STAT_COUNTER, per render).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Report {
    /// `(name, value)` in the order the method added them.
    pub counters: Vec<(&'static str, u64)>,
}

impl Report {
    /// Adds a counter.
    pub fn add(&mut self, name: &'static str, value: u64) {
        self.counters.push((name, value));
    }
    /// The value of counter `name`.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<u64> {
        self.counters.iter().find(|c| c.0 == name).map(|c| c.1)
    }
    /// True when the method ran another method's algorithm for part or all of the view: its
    /// counter [`Report::FALLBACK`] is above zero. Such a result is not that method's, and
    /// verify and stress fail its row.
    #[must_use]
    pub fn fell_back(&self) -> bool {
        self.get(Self::FALLBACK).is_some_and(|n| n > 0)
    }
    /// The counter a method adds, above zero, wherever it hands work to another method
    /// (Newell past its split cap, Schumacker without separable clusters, a CSG method on a
    /// scene without a boolean operation).
    pub const FALLBACK: &'static str = "fallback";
    /// True when an exact geometric operation of the method failed: its counter
    /// [`Report::CLIP_FAILURES`] is above zero. Such a result is wrong where the failure
    /// lies, whatever it matches, and verify and stress fail its row.
    #[must_use]
    pub fn clip_failed(&self) -> bool {
        self.get(Self::CLIP_FAILURES).is_some_and(|n| n > 0)
    }
    /// The counter a method adds, above zero, for every clip, split or difference that failed
    /// (Weiler–Atherton's region operations on a coordinate beyond the clipper's range):
    /// never a silent skip.
    pub const CLIP_FAILURES: &'static str = "clip_failures";
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (k, v)) in self.counters.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{k} {v}")?;
        }
        Ok(())
    }
}

/// A visible set and the report of the render that made it.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    /// The result.
    pub visible: VisibleSet,
    /// Counters.
    pub report: Report,
}

/// A hidden-surface method.
pub trait HiddenSurface: Send + Sync {
    /// Stable name (DESIGN.md "Method names").
    fn name(&self) -> &'static str;
    /// Computes the visible set of `view`. Only exact inside [`HiddenSurface::domain`].
    fn render(&self, view: &View<'_>) -> Rendered;
    /// Where the method can run and, if it is [`HiddenSurface::exact`], is exact (default:
    /// everywhere).
    fn domain(&self) -> Domain {
        Domain::ANY
    }
    /// True when the method computes the visible set exactly inside its domain (the default);
    /// false for approximations (a depth sort without splitting, reduced depth precision),
    /// whose mismatches verify reports without failing.
    fn exact(&self) -> bool {
        true
    }
    /// The first requirement of the domain that `view` fails, if any: by default
    /// [`Domain::violation_in`]; a method whose requirement only it can check (by trying)
    /// adds that check here.
    fn violation(&self, view: &View<'_>) -> Option<Requirement> {
        self.domain().violation_in(view)
    }
    /// [`HiddenSurface::render`] after checking the domain (scene and view).
    ///
    /// # Errors
    /// [`DomainError`] naming the requirement the view breaks (nothing is rendered).
    fn render_checked(&self, view: &View<'_>) -> Result<Rendered, DomainError> {
        match self.violation(view) {
            Some(requirement) => Err(DomainError {
                method: self.name(),
                requirement,
            }),
            None => Ok(self.render(view)),
        }
    }
}
