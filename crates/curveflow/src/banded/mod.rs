//! Solvers for the cyclic (periodic) banded and block-banded systems of the schemes. Each owns its
//! workspace, sized once for `n` unknowns, so that a time step allocates nothing.

mod block_tridiagonal;
mod pentadiagonal;
mod tridiagonal;

pub use block_tridiagonal::{Block3, BlockRow, CyclicBlockTridiagonal};
pub use pentadiagonal::{
    Bands, CyclicPentadiagonal, GaussSeidel, GaussSeidelFailure, PentadiagonalMatrix, Rows,
    SolveFailure,
};
pub use tridiagonal::{CyclicTridiagonal, RowBlocks, Tridiagonal, TridiagonalRows};

/// Longest block of rows the direct eliminations ask a [`Rows`] or a [`TridiagonalRows`]
/// for at once: 256 rows of five bands take 10 KiB, so a block computed just in time stays
/// in the L1 cache until the elimination has read it.
pub const BLOCK_ROWS: usize = 256;

/// A pivot that vanished or overflowed: the row where elimination broke.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SingularPivot {
    /// Row of the failing pivot.
    pub row: usize,
}
