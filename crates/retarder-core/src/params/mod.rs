//! Scenario parameters: **declared once** ([`table`]), read and checked here.
//!
//! A parameter's declaration ([`spec::Param`]) holds its key path, unit, default (a value, or
//! computed from the parameters declared before it), range, one-line meaning and where it
//! lives in the model (a getter and a setter on [`crate::scenario::Scenario`]). From it
//! derive:
//! - reading input of any format ([`resolve::resolve`] over a [`value::Value`] tree: TOML and
//!   JSON files in `retarder-io`, later Python dicts and FMU parameters), with unknown keys
//!   refused ("did you mean"), ranges checked, unused keys warned about;
//! - the check every simulation runs first ([`crate::scenario::Scenario::check`]);
//! - the resolved scenario written back ([`resolve::to_value`]: `scenario.json`), which reads
//!   back to the same scenario, bit for bit;
//! - `retarder check`'s listing ([`resolve::listing`]) and the reference tables of
//!   docs/scenario.md ([`doc::reference`]).

pub mod custom;
pub mod doc;
pub mod rating;
pub mod resolve;
pub mod signal;
pub mod spec;
pub mod table;
pub mod value;

pub use resolve::{resolve, to_value, LoadedProfile, Loader, NoFiles, ProfileKind, Resolved};
pub use spec::{Issue, Param};
pub use table::params;
pub use value::Value;
