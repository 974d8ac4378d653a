//! Solvers for the cyclic (periodic) banded systems of the schemes. Each owns its
//! workspace, sized once for `n` unknowns, so that a time step allocates nothing.

mod pentadiagonal;
mod tridiagonal;

pub use pentadiagonal::{
    Bands, CyclicPentadiagonal, GaussSeidel, GaussSeidelFailure, PentadiagonalMatrix, Rows,
    BLOCK_ROWS,
};
pub use tridiagonal::CyclicTridiagonal;

/// A pivot that vanished or overflowed: the row where elimination broke.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SingularPivot {
    /// Row of the failing pivot.
    pub row: usize,
}
