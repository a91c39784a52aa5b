//! Aircraft descriptions: the TOML file format, its validation, the content hash and
//! parameter overrides (paper section 4).
//!
//! [`parse`] takes the file's text (this crate does no I/O) and a name for messages, and
//! returns the description or every problem found, each located by line and key path.

mod error;
mod hash;
mod overrides;
mod parse;
mod schema;
mod types;
mod validate;

pub use error::{DescriptionError, LocatedProblem};
pub use hash::AircraftHash;
pub use overrides::Override;
pub use parse::{parse, LoadedDescription};
pub use schema::{json_schema, json_schema_text};
pub use types::*;
pub use validate::unit_scale;
