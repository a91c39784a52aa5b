//! `vtol-dynamics`: the flight-dynamics engine.
//!
//! An aircraft is a tree of elements (fuselage, wings, rotors, hinges, control surfaces)
//! described in a TOML file ([`description`]), built into an [`model::Aircraft`], and
//! integrated as a 6-DoF rigid body. The state derivative `f(x, u)` is a pure function
//! used by simulation, trim and linearization alike. No I/O, no threads, no bus.
//!
//! Conventions: SI units and radians inside; NED earth axes, FRD body axes; scalar-first
//! quaternions in files and outputs.

pub mod aero;
pub mod analysis;
pub mod atmosphere;
pub mod description;
pub mod dynamics;
pub mod integrate;
pub mod lanes;
pub mod limits;
pub mod linearize;
pub mod loads;
pub mod lsq;
pub mod model;
pub mod modes;
pub mod mutate;
pub mod problems;
pub mod rotor;
pub mod simulate;
pub mod state;
pub mod toml_located;
pub mod trim;
pub mod units;
mod wide_n;
