//! The eigen-decompositions behind the weighted pseudo-inverse of the allocator, kept for
//! reuse. Between steps the set of free effectors and the axis weights rarely change, while
//! the 6 × 6 symmetric eigen-decomposition of `A = Σ w⁻¹ (Q b)(Q b)ᵀ` is the largest cost of
//! an allocation. An entry is reused only for the same free set and the same weights, bit for
//! bit, and the effectiveness columns are fixed between interpolations (an interpolated allocator
//! clears them), so an allocation from a reused entry is exactly the one computed afresh.

use nalgebra::{Matrix6, SymmetricEigen, U6};

/// Decompositions held: the free sets met within one redistributed allocation (all free, then
/// one or two saturation rounds) and the step before.
const ENTRIES: usize = 4;

#[derive(Clone, Debug)]
struct Entry {
    free: Vec<bool>,
    q_bits: [u64; 6],
    eig: SymmetricEigen<f64, U6>,
    last_used: u64,
    valid: bool,
}

/// A few decompositions, least recently used replaced first; no heap allocation after
/// [`Decompositions::new`].
#[derive(Clone, Debug)]
pub(super) struct Decompositions {
    entries: Vec<Entry>,
    clock: u64,
}

impl Decompositions {
    /// Room for allocations over `m` effectors.
    pub(super) fn new(m: usize) -> Self {
        let empty = || Entry {
            free: Vec::with_capacity(m),
            q_bits: [0; 6],
            eig: SymmetricEigen::new(Matrix6::zeros()),
            last_used: 0,
            valid: false,
        };
        Decompositions { entries: (0..ENTRIES).map(|_| empty()).collect(), clock: 0 }
    }

    /// Forgets every decomposition (the effectiveness columns changed).
    pub(super) fn clear(&mut self) {
        for e in &mut self.entries {
            e.valid = false;
        }
    }

    /// The decomposition for `free` and `q`, from `matrix` (A for them) when not held.
    pub(super) fn get(&mut self, free: &[bool], q: &[f64; 6], matrix: impl FnOnce() -> Matrix6<f64>) -> &SymmetricEigen<f64, U6> {
        self.clock += 1;
        let q_bits = q.map(f64::to_bits);
        let found = self.entries.iter().position(|e| e.valid && e.q_bits == q_bits && e.free == free);
        let i = match found {
            Some(i) => i,
            None => {
                let i = (0..ENTRIES).min_by_key(|&i| (self.entries[i].valid, self.entries[i].last_used)).unwrap_or(0);
                let e = &mut self.entries[i];
                e.free.clear();
                e.free.extend_from_slice(free);
                e.q_bits = q_bits;
                e.eig = SymmetricEigen::new(matrix());
                e.valid = true;
                i
            }
        };
        self.entries[i].last_used = self.clock;
        &self.entries[i].eig
    }
}
