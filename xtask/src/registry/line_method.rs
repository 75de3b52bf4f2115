//! The registry of hidden-line methods ([`LineMethod`]): one enum, one match. A new line
//! method is added here and is then run by `render --lines`, `verify` and `stress`.

/// Every registered hidden-line method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LineMethod {
    /// Roberts' edge-volume tests (visibility-object).
    Roberts,
    /// Appel's quantitative invisibility (visibility-object).
    Appel,
}

impl clap::ValueEnum for LineMethod {
    fn value_variants<'a>() -> &'a [Self] {
        &LineMethod::ALL
    }
    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.name()))
    }
}

impl LineMethod {
    /// All line methods.
    pub const ALL: [LineMethod; 2] = [LineMethod::Roberts, LineMethod::Appel];

    /// The method object, drawing `edges`.
    pub fn instance(self, edges: raster_core::EdgeSelection) -> Box<dyn raster_core::HiddenLine> {
        match self {
            LineMethod::Roberts => Box::new(visibility_object::Roberts { edges }),
            LineMethod::Appel => Box::new(visibility_object::Appel { edges }),
        }
    }

    /// Stable name.
    pub fn name(self) -> &'static str {
        self.instance(raster_core::EdgeSelection::All).name()
    }
}
