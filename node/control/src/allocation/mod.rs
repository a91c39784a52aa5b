//! Control allocation: a total body wrench demand → effector values, by the aircraft file's
//! mixers or a weighted pseudo-inverse of the control-effectiveness matrix with saturation
//! handling; failed effectors are excluded. [`Allocator`] is the core (see [`allocator`]
//! for the method and its sources); the allocation bridge of `vtol-bridges` runs it on the
//! bus.

pub mod allocator;
mod decompositions;
mod options;

pub use allocator::{AllocationInfo, Allocator, EffectorState};
pub use options::{AllocationMethod, AllocationOptions, DEFAULT_AXIS_PRIORITY};
