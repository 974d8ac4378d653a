//! Cyclic pentadiagonal systems: a direct O(n) elimination, and the Gauss–Seidel
//! iteration Mikula & Ševčovič use for them.
//!
//! The fourth-order operators of surface diffusion are neither diagonally dominant nor
//! symmetric once the advection terms enter, so the direct solver pivots. Its ordering
//! keeps the cost linear: the last two unknowns form a border (they carry the cyclic
//! corners), the first `n − 2` rows are eliminated with threshold partial pivoting among
//! the three rows that reach each column (a row below takes over only where its entry is
//! ten times the diagonal candidate's), and the two border rows, eliminated alongside, end
//! as a 2×2 Schur complement. Row interchanges widen the upper band from two to four
//! entries, which is all the fill there is.

use std::ops::Range;

use super::{SingularPivot, BLOCK_ROWS};
use crate::error::Result;
use crate::workspace;

/// A cyclic pentadiagonal matrix: row `i` is
/// `a[i] u[i−2] + b[i] u[i−1] + c[i] u[i] + d[i] u[i+1] + e[i] u[i+2]`, indices mod n.
///
/// For n = 4 the entries `a[i]` and `e[i]` fall on the same column and add up.
#[derive(Debug, Clone, PartialEq)]
pub struct PentadiagonalMatrix {
    /// Coefficients of `u[i−2]`.
    pub a: Vec<f64>,
    /// Coefficients of `u[i−1]`.
    pub b: Vec<f64>,
    /// Diagonal.
    pub c: Vec<f64>,
    /// Coefficients of `u[i+1]`.
    pub d: Vec<f64>,
    /// Coefficients of `u[i+2]`.
    pub e: Vec<f64>,
}

impl PentadiagonalMatrix {
    /// The zero matrix of order `n`; [`crate::Error::OutOfMemory`] if it cannot be allocated.
    pub fn zeros(n: usize) -> Result<Self> {
        let z = || workspace::zeros(n);
        Ok(Self {
            a: z()?,
            b: z()?,
            c: z()?,
            d: z()?,
            e: z()?,
        })
    }

    /// Order of the matrix.
    pub fn len(&self) -> usize {
        self.c.len()
    }

    /// Whether the matrix has no rows.
    pub fn is_empty(&self) -> bool {
        self.c.is_empty()
    }

    /// The diagonals `[a, b, c, d, e]`, mutably, as separate slices of one length: loops
    /// that write several of them through these vectorise, where writes through the
    /// struct's fields make the compiler reload every pointer after each store.
    ///
    /// # Panics
    ///
    /// If a band is shorter than `c` (longer ones are cut to its length).
    pub fn bands_mut(&mut self) -> [&mut [f64]; 5] {
        let n = self.len();
        let Self { a, b, c, d, e } = self;
        [
            &mut a[..n],
            &mut b[..n],
            &mut c[..n],
            &mut d[..n],
            &mut e[..n],
        ]
    }

    /// The diagonals, borrowed, as the solvers take them. Their lengths are not checked
    /// here: the solvers panic if the public vectors were given different lengths.
    pub fn bands(&self) -> Bands<'_> {
        Bands {
            a: &self.a,
            b: &self.b,
            c: &self.c,
            d: &self.d,
            e: &self.e,
        }
    }
}

/// The five diagonals of a cyclic pentadiagonal matrix, borrowed (the layout of
/// [`PentadiagonalMatrix`]): the stored source of [`Rows`].
#[derive(Debug, Clone, Copy)]
pub struct Bands<'a> {
    /// Coefficients of `u[i−2]`.
    pub a: &'a [f64],
    /// Coefficients of `u[i−1]`.
    pub b: &'a [f64],
    /// Diagonal.
    pub c: &'a [f64],
    /// Coefficients of `u[i+1]`.
    pub d: &'a [f64],
    /// Coefficients of `u[i+2]`.
    pub e: &'a [f64],
}

impl<'a> Bands<'a> {
    /// Order of the matrix.
    pub fn len(&self) -> usize {
        self.c.len()
    }

    /// Whether the matrix has no rows.
    pub fn is_empty(&self) -> bool {
        self.c.is_empty()
    }

    /// `out = A u` (cyclic), for residuals and tests; `u` and `out` should have the
    /// matrix's order. A shorter `out` silently receives only the first rows of the product.
    ///
    /// # Panics
    ///
    /// If `out` is longer than the bands, or `u` shorter than them.
    pub fn mul_vec(&self, u: &[f64], out: &mut [f64]) {
        let n = self.len();
        for (i, o) in out.iter_mut().enumerate() {
            let at = |offset: usize| u[(i + n + offset - 2) % n];
            *o = self.a[i] * at(0)
                + self.b[i] * at(1)
                + self.c[i] * u[i]
                + self.d[i] * at(3)
                + self.e[i] * at(4);
        }
    }

    fn assert_square(&self) {
        let n = self.len();
        for band in [self.a, self.b, self.d, self.e] {
            assert_eq!(band.len(), n, "the five bands must have one length");
        }
    }
}

/// The rows of a cyclic pentadiagonal matrix as the direct solver reads them: the
/// interior rows in consecutive blocks of at most [`BLOCK_ROWS`] ([`Rows::block`]), and
/// the few rows at the corners one at a time ([`Rows::row`]).
///
/// Stored [`Bands`] are one source. A scheme can be another and compute its rows a short
/// block at a time, when the elimination reaches them: the matrix then never goes
/// through memory. At large n, writing the five bands and reading them back is a large
/// part of a step's traffic (the surface-diffusion stepper does this).
pub trait Rows {
    /// Order of the matrix.
    fn order(&self) -> usize;

    /// Row `i` as its diagonals `[a, b, c, d, e]` (see [`PentadiagonalMatrix`]).
    fn row(&self, i: usize) -> [f64; 5];

    /// Rows `rows` as bands holding row `i` at index `i − offset`, and `offset`. The
    /// elimination asks for consecutive blocks from row 3 up to row `n − 5`, in
    /// increasing order, each at most [`BLOCK_ROWS`] long (possibly empty).
    fn block(&mut self, rows: Range<usize>) -> (Bands<'_>, usize);
}

impl Rows for Bands<'_> {
    /// The order, after checking that the five bands have it.
    ///
    /// # Panics
    ///
    /// If a band differs in length from `c` ("the five bands must have one length").
    fn order(&self) -> usize {
        self.assert_square();
        self.len()
    }

    #[inline(always)]
    fn row(&self, i: usize) -> [f64; 5] {
        [self.a[i], self.b[i], self.c[i], self.d[i], self.e[i]]
    }

    fn block(&mut self, _: Range<usize>) -> (Bands<'_>, usize) {
        (*self, 0)
    }
}

/// One row during the elimination: `band[c]` is the coefficient of column `j + c` where
/// `j` is the column being eliminated, `border` those of columns `n − 2` and `n − 1`.
#[derive(Debug, Clone, Copy)]
struct Row {
    band: [f64; 5],
    border: [f64; 2],
}

impl Row {
    const ZERO: Self = Self {
        band: [0.0; 5],
        border: [0.0; 2],
    };

    /// The same row seen from the next column (its entry in the eliminated column is gone).
    #[inline(always)]
    fn shifted(self) -> Self {
        let [_, b1, b2, b3, b4] = self.band;
        Self {
            band: [b1, b2, b3, b4, 0.0],
            ..self
        }
    }

    /// Subtracts the multiple of the pivot row that clears column `j`; returns the multiplier.
    #[inline(always)]
    fn eliminate(&mut self, inv_pivot: f64, pivot: &Self) -> f64 {
        let factor = self.band[0] * inv_pivot;
        for c in 1..5 {
            self.band[c] -= factor * pivot.band[c];
        }
        for c in 0..2 {
            self.border[c] -= factor * pivot.border[c];
        }
        factor
    }
}

/// Why a direct pentadiagonal solve failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolveFailure {
    /// A pivot vanished or overflowed: the matrix is singular, or numerically so.
    Singular(SingularPivot),
    /// The matrix may be regular, but its leading `n − 2` block is so much worse
    /// conditioned that the solution would lose more than half its digits: unknown `row`
    /// depends on the border unknowns by `coupling` (see [`CyclicPentadiagonal`]).
    BorderCoupling {
        /// The row where the coupling was found too strong.
        row: usize,
        /// Its coupling, U's border entries over the pivot (above 1e8, or not finite).
        coupling: f64,
    },
}

impl From<SingularPivot> for SolveFailure {
    fn from(pivot: SingularPivot) -> Self {
        Self::Singular(pivot)
    }
}

/// Direct solver for cyclic pentadiagonal systems of a fixed order `n ≥ 4`, for one or
/// two right-hand sides (the x and y coordinates share one matrix, so they share one
/// elimination), and for two systems at once ([`CyclicPentadiagonal::solve_pair`]). The
/// workspace is sized in [`CyclicPentadiagonal::new`]; a solve allocates nothing.
///
/// Gaussian elimination with threshold partial pivoting restricted to the band (see the
/// module notes), so it is exact to round-off for every system whose leading `n − 2` block
/// is regular and not much worse conditioned than the whole matrix — every diagonally
/// dominant system and every system of the surface-diffusion scheme. Where that block is
/// much worse conditioned, the couplings to the border unknowns grow along the
/// elimination; where they pass 1e8 at the end of a block of [`BLOCK_ROWS`] columns (where
/// they are checked), the solve fails instead of returning a solution that lost more than
/// half its digits.
///
/// # Where the time goes
///
/// The right-hand sides are eliminated along with the matrix, in the same pass, and only
/// U is stored for the back substitution: the multipliers and interchanges are used once,
/// at once. Each column's elimination waits for the previous one (a division, then the
/// updates that make the next pivot), so the pass is bound by that chain's latency, and
/// the right-hand sides' updates, which branch off it, ride along almost free. The back
/// substitution is a chain too, so two of them (two right-hand sides, or two systems)
/// run interleaved in one loop. Two eliminations interleaved were slower than two in
/// sequence: their windows of five rows spill out of the registers. One and two
/// right-hand sides, and one or two systems at a time, give bit-identical solutions.
///
/// The matrix comes as [`Rows`], read in blocks of [`BLOCK_ROWS`] rows, so a caller can
/// compute its rows just in time instead of storing them; [`Bands`] are the stored case.
/// The rows the last columns need from the end of the matrix are taken before the
/// elimination starts, which keeps the column loop free of edge cases.
#[derive(Debug, Clone)]
pub struct CyclicPentadiagonal {
    /// Row `j` of U: `1 / pivot` in slot 0, then the coefficients of columns `j+1..=j+4`.
    upper: Vec<[f64; 5]>,
    /// Row `j` of U in the border columns `n − 2`, `n − 1`.
    border: Vec<[f64; 2]>,
}

impl CyclicPentadiagonal {
    /// Workspace for systems of `n ≥ 4` unknowns; [`crate::Error::OutOfMemory`] if it cannot be
    /// allocated.
    ///
    /// # Panics
    ///
    /// If `n < 4`.
    pub fn new(n: usize) -> Result<Self> {
        assert!(
            n >= 4,
            "a cyclic pentadiagonal system needs at least 4 unknowns"
        );
        Ok(Self {
            upper: workspace::filled(n - 2, [0.0; 5])?,
            border: workspace::filled(n - 2, [0.0; 2])?,
        })
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.upper.len() + 2
    }

    /// Always false (a system has at least four unknowns).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Solves `A u = f` in place: `u` holds `f` on entry and the solution on return.
    ///
    /// # Errors
    ///
    /// [`SolveFailure::Singular`] at the first pivot that is zero or not finite, or
    /// [`SolveFailure::BorderCoupling`] where the unknowns' couplings to the two border
    /// unknowns grew past 1e8 at the end of a block of columns (the ordering's limit, see
    /// the type's notes); `u` is then not usable. The solution itself is not checked: a NaN
    /// in `f` gives NaN out with `Ok`, and a numerically singular matrix can return `Ok`
    /// with huge values.
    ///
    /// # Panics
    ///
    /// If `u`'s length or the order of `m` differs from the solver's, or if `m` is
    /// [`Bands`] of different lengths.
    pub fn solve(&mut self, m: impl Rows, u: &mut [f64]) -> Result<(), SolveFailure> {
        let [border] = self.eliminate(m, [u])?;
        self.back_substitute(border, u);
        Ok(())
    }

    /// Solves `A u = f` and `A v = g` with one elimination, in place like [`Self::solve`].
    ///
    /// # Errors
    ///
    /// As [`Self::solve`].
    ///
    /// # Panics
    ///
    /// As [`Self::solve`], for `u` and for `v`.
    pub fn solve2(
        &mut self,
        m: impl Rows,
        u: &mut [f64],
        v: &mut [f64],
    ) -> Result<(), SolveFailure> {
        let [bu, bv] = self.eliminate(m, [&mut *u, &mut *v])?;
        back_substitute_pair((self, bu, u), (self, bv, v));
        Ok(())
    }

    /// Solves two independent systems, `A u = f` with `self` and `B v = g` with `other`,
    /// in place like [`Self::solve`], the back substitutions interleaved (see the type's
    /// notes).
    ///
    /// # Errors
    ///
    /// As [`Self::solve`]: a singular system reports its pivot, and neither solution is
    /// then usable.
    ///
    /// # Panics
    ///
    /// If the two solvers differ in order, or as [`Self::solve`] for either system.
    pub fn solve_pair(
        &mut self,
        other: &mut Self,
        (a, u): (impl Rows, &mut [f64]),
        (b, v): (impl Rows, &mut [f64]),
    ) -> Result<(), SolveFailure> {
        assert_eq!(
            other.len(),
            self.len(),
            "the two systems must have one order"
        );
        let [bu] = self.eliminate(a, [&mut *u])?;
        let [bv] = other.eliminate(b, [&mut *v])?;
        back_substitute_pair((self, bu, u), (other, bv, v));
        Ok(())
    }

    /// Eliminates the matrix and the right-hand sides `rhs` together, storing U; the
    /// interior of each `rhs` then holds its eliminated values. Returns the two border
    /// unknowns of each right-hand side.
    fn eliminate<const K: usize>(
        &mut self,
        mut m: impl Rows,
        mut rhs: [&mut [f64]; K],
    ) -> Result<[[f64; 2]; K], SolveFailure> {
        let n = self.len();
        assert_eq!(m.order(), n, "matrix order differs from the solver's");
        for r in &rhs {
            assert_eq!(
                r.len(),
                n,
                "right-hand side length differs from the solver's"
            );
        }
        let border = [m.row(n - 2), m.row(n - 1)];
        let Window([mut w0, mut w1, mut w2, mut top, mut bottom]) = Window::start(&m, border);
        let tail = Tail::of(&m, n, border);
        let mut windows = rhs.each_ref().map(|r| rhs_window(r));
        let mut regular = true;
        let interior = n - 2;
        let mut j = 0;
        while j < interior {
            let end = (j + BLOCK_ROWS).min(interior);
            // Column j takes in row j + 3; the rows from n − 4 on are the tail's.
            let entering = (j + 3).min(n - 4)..(end + 3).min(n - 4);
            let (block, offset) = m.block(entering);
            for col in j..end {
                let rows = [&mut w0, &mut w1, &mut w2, &mut top, &mut bottom];
                let matrix = (&block, offset, &tail);
                regular &= eliminate_column(col, n, matrix, self, rows, &mut rhs, &mut windows);
            }
            regular &= self.coupling_is_acceptable(end - 1);
            j = end;
        }
        if !regular {
            self.first_singular_pivot()?;
            return Err(self.first_strong_coupling());
        }
        let schur = Schur::of(top, bottom, n)?;
        Ok(windows.map(|[_, _, _, ft, fb]| schur.solve(ft, fb)))
    }

    /// The first checked row whose coupling passed the limit, for an elimination whose
    /// pivots were all sound.
    #[cold]
    fn first_strong_coupling(&self) -> SolveFailure {
        let n = self.len();
        let mut checked = (BLOCK_ROWS - 1..n - 2).step_by(BLOCK_ROWS).chain([n - 3]);
        let row = checked
            .find(|&j| !self.coupling_is_acceptable(j))
            .unwrap_or(n - 3);
        SolveFailure::BorderCoupling {
            row,
            coupling: self.border_coupling(row),
        }
    }

    /// Whether unknown `j`'s coupling is finite and within [`MAX_BORDER_COUPLING`].
    fn coupling_is_acceptable(&self, j: usize) -> bool {
        self.border_coupling(j) <= MAX_BORDER_COUPLING
    }

    /// How strongly unknown `j` depends on the two border unknowns in U, relative to its
    /// pivot (see [`MAX_BORDER_COUPLING`]).
    fn border_coupling(&self, j: usize) -> f64 {
        let [g, h] = self.border[j];
        g.abs().max(h.abs()) * self.upper[j][0].abs()
    }

    /// The first pivot of the recorded elimination that vanished or overflowed.
    ///
    /// The elimination runs on past one (see [`eliminate_column`]); this finds it.
    #[cold]
    fn first_singular_pivot(&self) -> Result<(), SingularPivot> {
        match self
            .upper
            .iter()
            .position(|row| !(row[0].is_finite() && row[0] != 0.0))
        {
            Some(row) => Err(SingularPivot { row }),
            None => Ok(()),
        }
    }

    /// Writes the border unknowns and substitutes backwards through U.
    fn back_substitute(&self, border: [f64; 2], r: &mut [f64]) {
        let mut back = Backward::start(border, r);
        for j in (0..self.len() - 2).rev() {
            back = back.column(j, self, r);
        }
    }
}

/// [`CyclicPentadiagonal::back_substitute`] for two right-hand sides, interleaved; the two
/// factorizations may be one.
fn back_substitute_pair(
    (first, border_u, u): (&CyclicPentadiagonal, [f64; 2], &mut [f64]),
    (second, border_v, v): (&CyclicPentadiagonal, [f64; 2], &mut [f64]),
) {
    let n = first.len();
    assert_eq!(second.len(), n, "the two systems must have one order");
    let (mut bu, mut bv) = (Backward::start(border_u, u), Backward::start(border_v, v));
    for j in (0..n - 2).rev() {
        bu = bu.column(j, first, u);
        bv = bv.column(j, second, v);
    }
}

/// The rows in play while a column is eliminated: the three that reach it (original
/// rows j, j+1, j+2, less those already chosen as pivots) and the two border rows.
struct Window([Row; 5]);

impl Window {
    /// The first window, with the `border` rows n − 2 and n − 1 (taken once for the
    /// window and the [`Tail`], since a source may compute its rows).
    fn start(m: &impl Rows, border: [[f64; 5]; 2]) -> Self {
        let n = m.order();
        let [before_last, last] = border;
        Self([
            edge_row(m.row(0), n, 0),
            edge_row(m.row(1), n, 1),
            edge_row(m.row(2), n, 2),
            border_row(before_last, n, n - 2),
            border_row(last, n, n - 1),
        ])
    }
}

/// What the elimination needs from the last rows, taken before it starts: rows `n − 4`
/// and `n − 3` as they enter, and the two border rows.
struct Tail {
    entering: [Row; 2],
    border: [[f64; 5]; 2],
}

impl Tail {
    fn of(m: &impl Rows, n: usize, border: [[f64; 5]; 2]) -> Self {
        Self {
            entering: [n - 4, n - 3].map(|i| edge_row(m.row(i), n, i)),
            border,
        }
    }

    /// Row `i ≥ n − 4` as it enters (rows past the interior are zero).
    fn entering(&self, n: usize, i: usize) -> Row {
        match i + 4 - n {
            0 => self.entering[0],
            1 => self.entering[1],
            _ => Row::ZERO,
        }
    }
}

/// A right-hand side's entries in the window's rows, in the same order.
fn rhs_window(r: &[f64]) -> [f64; 5] {
    let n = r.len();
    let at = |i: usize| if i < n - 2 { r[i] } else { 0.0 };
    [at(0), at(1), at(2), r[n - 2], r[n - 1]]
}

/// Pivots and eliminates column `j` of the matrix and of each right-hand side, stores
/// row `j` of U in `out` and moves the windows on; false if the pivot vanished or
/// overflowed.
///
/// The rows are the caller's named locals, passed by reference into this inlined
/// function, which is what keeps them in registers: a window struct passed by value or
/// by reference from column to column was 30–40 % slower. A singular pivot does not stop
/// the elimination (the branch would cost as much as the check); the steps after it are
/// garbage that [`CyclicPentadiagonal::first_singular_pivot`] keeps from being used.
#[inline(always)]
fn eliminate_column<const K: usize>(
    j: usize,
    n: usize,
    (block, offset, tail): (&Bands<'_>, usize, &Tail),
    out: &mut CyclicPentadiagonal,
    [w0, w1, w2, top, bottom]: [&mut Row; 5],
    rhs: &mut [&mut [f64]; K],
    windows: &mut [[f64; 5]; K],
) -> bool {
    let interior = n - 2;
    let (own, below, further) = (w0.band[0].abs(), w1.band[0].abs(), w2.band[0].abs());
    if below.max(further) > INTERCHANGE_RATIO * own {
        if further > below {
            std::mem::swap(w0, w2);
            windows.iter_mut().for_each(|f| f.swap(0, 2));
        } else {
            std::mem::swap(w0, w1);
            windows.iter_mut().for_each(|f| f.swap(0, 1));
        }
    }
    let pivot = w0.band[0];
    let inv = 1.0 / pivot;
    let l1 = w1.eliminate(inv, w0);
    let l2 = w2.eliminate(inv, w0);
    let lt = top.eliminate(inv, w0);
    let lb = bottom.eliminate(inv, w0);
    let regular = pivot != 0.0 && pivot.is_finite();
    let floor = NEGLIGIBLE * pivot.abs();
    drop_below(&mut w1.border, floor);
    drop_below(&mut w2.border, floor);
    drop_below(&mut top.band, floor);
    drop_below(&mut bottom.band, floor);
    let mut stored = w0.band;
    stored[0] = inv;
    out.upper[j] = stored;
    out.border[j] = w0.border;
    let i = j + 3;
    for (f, r) in windows.iter_mut().zip(rhs.iter_mut()) {
        let [f0, f1, f2, ft, fb] = *f;
        r[j] = f0;
        let entering = if i < interior { r[i] } else { 0.0 };
        *f = [
            f1 - l1 * f0,
            f2 - l2 * f0,
            entering,
            ft - lt * f0,
            fb - lb * f0,
        ];
    }
    *w0 = w1.shifted();
    *w1 = w2.shifted();
    *w2 = if i + 2 < interior {
        // Every row but the first two and the last two: the whole band is interior.
        Row {
            band: block.row(i - offset),
            border: [0.0; 2],
        }
    } else {
        tail.entering(n, i)
    };
    *top = top.shifted();
    *bottom = bottom.shifted();
    // Border rows reach interior columns only at 0, 1, n−4 and n−3; the first two start
    // in the window, the last two enter here.
    let entering = j + 5;
    if entering < interior && entering + 4 >= n {
        top.band[4] = border_coefficient(tail.border[0], n, n - 2, entering);
        bottom.band[4] = border_coefficient(tail.border[1], n, n - 1, entering);
    }
    regular
}

/// The border rows' 2×2 Schur complement, factored with partial pivoting: whether its
/// rows were swapped, the pivot, the multiplier, the pivot row's second entry and the
/// last pivot.
struct Schur {
    swapped: bool,
    pivot: f64,
    factor: f64,
    top_last: f64,
    last: f64,
}

impl Schur {
    fn of(mut top: Row, mut bottom: Row, n: usize) -> Result<Self, SingularPivot> {
        let swapped = bottom.border[0].abs() > top.border[0].abs();
        if swapped {
            std::mem::swap(&mut top, &mut bottom);
        }
        let pivot = top.border[0];
        if pivot == 0.0 || !pivot.is_finite() {
            return Err(SingularPivot { row: n - 2 });
        }
        let factor = bottom.border[0] / pivot;
        let last = bottom.border[1] - factor * top.border[1];
        if last == 0.0 || !last.is_finite() {
            return Err(SingularPivot { row: n - 1 });
        }
        Ok(Self {
            swapped,
            pivot,
            factor,
            top_last: top.border[1],
            last,
        })
    }

    /// The border unknowns `u[n−2]`, `u[n−1]` from the eliminated border entries.
    fn solve(&self, mut ft: f64, mut fb: f64) -> [f64; 2] {
        if self.swapped {
            std::mem::swap(&mut ft, &mut fb);
        }
        let un = (fb - self.factor * ft) / self.last;
        let um = (ft - self.top_last * un) / self.pivot;
        [um, un]
    }
}

/// The back substitution's carried values: the border unknowns and the next four
/// unknowns (zero past the interior, where U has no entries).
#[derive(Clone, Copy)]
struct Backward {
    border: [f64; 2],
    ahead: [f64; 4],
}

impl Backward {
    fn start(border: [f64; 2], r: &mut [f64]) -> Self {
        let n = r.len();
        r[n - 2..].copy_from_slice(&border);
        Self {
            border,
            ahead: [0.0; 4],
        }
    }

    #[inline(always)]
    fn column(self, j: usize, f: &CyclicPentadiagonal, r: &mut [f64]) -> Self {
        let row = f.upper[j];
        let [g, h] = f.border[j];
        let [um, un] = self.border;
        let [u1, u2, u3, u4] = self.ahead;
        let s = r[j] - g * um - h * un - row[1] * u1 - row[2] * u2 - row[3] * u3 - row[4] * u4;
        let u = s * row[0];
        r[j] = u;
        Self {
            border: self.border,
            ahead: [u, u1, u2, u3],
        }
    }
}

/// How much larger than the diagonal candidate a pivot from a row below must be to be
/// taken instead: threshold partial pivoting with threshold 1/10, the default relative
/// pivot tolerance of sparse direct solvers such as UMFPACK.
///
/// Each multiplier is then at most 10 in size where strict partial pivoting keeps it at
/// most 1, which bounds the growth of the entries by a constant for this band, and the
/// interchanges happen only where the diagonal is really small. The fourth-order
/// operators of surface diffusion are close to symmetric positive definite: their LU
/// needs no interchanges, but their below-diagonal entries are up to about twice the pivot
/// (the biharmonic `[1, −4, 6, −4, 1]` factors as `(1, −2, 1)` twice), so strict partial
/// pivoting interchanged rows at 65–99 % of the columns of the step's systems (Tables
/// 5.1–5.2, a fine circle), for nothing. The one comparison is also cheaper than strict
/// pivoting's two (BENCHMARKS.md, "Threshold pivoting").
const INTERCHANGE_RATIO: f64 = 10.0;

/// Largest coupling of an unknown to the border unknowns (its U entries in the border
/// columns over its pivot) that the elimination accepts.
///
/// For the systems the solver is for, these couplings decay along the elimination. They
/// grow geometrically where the leading `n − 2` block is much worse conditioned than the
/// whole matrix, and the solution then loses about as many digits as they have: a
/// diagonal of 1e-9 under a dominant subdiagonal (the matrix of the tests) gave errors of
/// 6e-10 at n = 56, 6e-8 at 64 and 2e11 at 128. Past 1e8, where half the digits are gone,
/// the solve fails with [`SolveFailure::BorderCoupling`] instead of returning such a
/// solution. Growth is steady, so the last row of each block of [`BLOCK_ROWS`] columns is
/// checked, not every row: a test in the column loop cost 16–20 % of a solve (it upsets
/// the loop's register allocation).
const MAX_BORDER_COUPLING: f64 = 1e8;

/// Relative size below which the couplings to the far corners are dropped.
///
/// Those couplings (the border rows' band entries, the other rows' border entries) decay
/// geometrically along the elimination. Left alone they sink into subnormal numbers, and
/// a long solve then spends most of its time in the slow subnormal arithmetic (5–20×
/// slower per node at n ≥ 1e4). Dropping them once they are 1e-64 of the current pivot
/// changes the solution far below round-off, unless rows of the matrix differ in scale
/// by more than ~1e48.
const NEGLIGIBLE: f64 = 1e-64;

#[inline(always)]
fn drop_below<const W: usize>(values: &mut [f64; W], floor: f64) {
    for v in values.iter_mut() {
        if v.abs() < floor {
            *v = 0.0;
        }
    }
}

/// Row `i` as it enters the elimination at column `max(i, 2) − 2`, for the first two and
/// the last two interior rows (`i < n − 2`; a zero row past them, which is never chosen
/// as pivot because the comparison is strict, and never changes): entries in interior
/// columns land in `band`, the wrapped ones and those in the border columns in `border`.
#[cold]
fn edge_row(coefficients: [f64; 5], n: usize, i: usize) -> Row {
    let interior = n - 2;
    let mut row = Row::ZERO;
    if i >= interior {
        return row;
    }
    let base = i.saturating_sub(2);
    for (offset, coef) in coefficients.into_iter().enumerate() {
        // Interior rows never wrap past n − 1; only rows 0 and 1 wrap below zero.
        let col = (i + n + offset - 2) % n;
        if col < interior {
            row.band[col - base] += coef;
        } else {
            row.border[col - interior] += coef;
        }
    }
    row
}

/// Border row `i ∈ {n − 2, n − 1}` seen from column 0: its entries in columns 0..5.
fn border_row(coefficients: [f64; 5], n: usize, i: usize) -> Row {
    let interior = n - 2;
    let mut row = Row::ZERO;
    for col in 0..interior.min(5) {
        row.band[col] = border_coefficient(coefficients, n, i, col);
    }
    for c in 0..2 {
        row.border[c] = border_coefficient(coefficients, n, i, interior + c);
    }
    row
}

/// Entry `(i, col)` of the matrix, summing the diagonals that land on `col`.
fn border_coefficient(coefficients: [f64; 5], n: usize, i: usize, col: usize) -> f64 {
    coefficients
        .into_iter()
        .enumerate()
        .filter(|&(offset, _)| (i + n + offset - 2) % n == col)
        .map(|(_, coef)| coef)
        .sum()
}

/// Why a Gauss–Seidel solve failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GaussSeidelFailure {
    /// A diagonal entry is zero or non-finite, so the iteration is undefined.
    ZeroDiagonal(SingularPivot),
    /// The increment was still above the tolerance after the sweep cap (or not finite).
    NotConverged {
        /// Sweeps made.
        sweeps: u32,
        /// Max-norm increment of the last sweep.
        change: f64,
    },
}

/// Gauss–Seidel for cyclic pentadiagonal systems with the paper's stopping rule: stop
/// once a sweep changes no unknown by more than `tol` (max norm, absolute).
///
/// This is the solver of the paper; the direct [`CyclicPentadiagonal`] is faster and
/// exact, while this one stops where the increment is small, which at the paper's
/// tolerance can still be ~1e-8 from the solution (NOTES item 9).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussSeidel {
    /// Largest max-norm increment of a final sweep (the paper's TOL).
    pub tol: f64,
    /// Most sweeps before giving up.
    pub max_sweeps: u32,
}

impl Default for GaussSeidel {
    /// The paper's TOL = 1e-10; the cap is far above the ~9000 sweeps the paper's
    /// unredistributed runs need at τ = 1e-3.
    fn default() -> Self {
        Self {
            tol: 1e-10,
            max_sweeps: 100_000,
        }
    }
}

impl GaussSeidel {
    /// Iterates on `u`, which holds the initial guess on entry and the last iterate on
    /// return; returns the number of sweeps made.
    ///
    /// # Panics
    ///
    /// If n < 4 or `f` or `u` differs in length from the bands ("sizes differ"), or if
    /// the five bands differ in length.
    pub fn solve(&self, m: Bands<'_>, f: &[f64], u: &mut [f64]) -> Result<u32, GaussSeidelFailure> {
        let n = m.len();
        m.assert_square();
        assert!(n >= 4 && f.len() == n && u.len() == n, "sizes differ");
        if let Some(row) = m.c.iter().position(|&c| c == 0.0 || !c.is_finite()) {
            return Err(GaussSeidelFailure::ZeroDiagonal(SingularPivot { row }));
        }
        let mut change = f64::INFINITY;
        for sweep in 1..=self.max_sweeps {
            change = 0.0;
            let mut update =
                |i: usize, im2: usize, im1: usize, ip1: usize, ip2: usize, u: &mut [f64]| {
                    let s = f[i]
                        - m.a[i] * u[im2]
                        - m.b[i] * u[im1]
                        - m.d[i] * u[ip1]
                        - m.e[i] * u[ip2];
                    let new = s * (1.0 / m.c[i]);
                    change = f64::max(change, (new - u[i]).abs());
                    u[i] = new;
                };
            update(0, n - 2, n - 1, 1, 2, u);
            update(1, n - 1, 0, 2, 3, u);
            for i in 2..n - 2 {
                update(i, i - 2, i - 1, i + 1, i + 2, u);
            }
            update(n - 2, n - 4, n - 3, n - 1, 0, u);
            update(n - 1, n - 3, n - 2, 0, 1, u);
            // `max` ignores NaN, so a diverged iterate is caught on the values themselves.
            if !change.is_finite() || u.iter().any(|v| !v.is_finite()) {
                return Err(GaussSeidelFailure::NotConverged {
                    sweeps: sweep,
                    change: f64::INFINITY,
                });
            }
            if change <= self.tol {
                return Ok(sweep);
            }
        }
        Err(GaussSeidelFailure::NotConverged {
            sweeps: self.max_sweeps,
            change,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Small deterministic generator (xorshift), so the tests need no dependency.
    struct Rng(u64);

    impl Rng {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    fn dense(m: &PentadiagonalMatrix) -> Vec<Vec<f64>> {
        let n = m.len();
        let mut a = vec![vec![0.0; n]; n];
        for i in 0..n {
            let diagonals = [m.a[i], m.b[i], m.c[i], m.d[i], m.e[i]];
            for (offset, coef) in diagonals.into_iter().enumerate() {
                a[i][(i + n + offset - 2) % n] += coef;
            }
        }
        a
    }

    /// Gaussian elimination with full-matrix partial pivoting, for two right-hand sides:
    /// the reference.
    fn dense_solve(mut a: Vec<Vec<f64>>, mut f: [Vec<f64>; 2]) -> [Vec<f64>; 2] {
        let n = a.len();
        for j in 0..n {
            let p = (j..n)
                .max_by(|&r, &s| a[r][j].abs().total_cmp(&a[s][j].abs()))
                .unwrap();
            a.swap(j, p);
            for g in f.iter_mut() {
                g.swap(j, p);
            }
            let (top, rest) = a.split_at_mut(j + 1);
            let pivot_row = &top[j];
            for (r, row) in rest.iter_mut().enumerate() {
                let l = row[j] / pivot_row[j];
                if l != 0.0 {
                    for c in j..n {
                        row[c] -= l * pivot_row[c];
                    }
                    for g in f.iter_mut() {
                        g[j + 1 + r] -= l * g[j];
                    }
                }
            }
        }
        for g in f.iter_mut() {
            for j in (0..n).rev() {
                let s: f64 = (j + 1..n).map(|c| a[j][c] * g[c]).sum();
                g[j] = (g[j] - s) / a[j][j];
            }
        }
        f
    }

    fn random_matrix(rng: &mut Rng, n: usize, dominant: bool) -> PentadiagonalMatrix {
        let mut m = PentadiagonalMatrix::zeros(n).unwrap();
        for i in 0..n {
            m.a[i] = rng.uniform();
            m.b[i] = rng.uniform();
            m.d[i] = rng.uniform();
            m.e[i] = rng.uniform();
            let off = m.a[i].abs() + m.b[i].abs() + m.d[i].abs() + m.e[i].abs();
            m.c[i] = if dominant {
                (1.0 + 0.5 * rng.uniform().abs()) * off + 1e-3
            } else {
                rng.uniform()
            };
        }
        m
    }

    /// A discrete biharmonic with random positive weights plus a small shift, advection
    /// and an indefinite diagonal perturbation: far from diagonally dominant (like the
    /// scheme's k- and x-systems), regular, with a pivot order that needs interchanges.
    fn biharmonic_like(rng: &mut Rng, n: usize) -> PentadiagonalMatrix {
        let w: Vec<f64> = (0..n).map(|_| 1.0 + 0.5 * rng.uniform()).collect();
        let mass: Vec<f64> = (0..n).map(|_| 1.0 + 0.5 * rng.uniform()).collect();
        let mut m = PentadiagonalMatrix::zeros(n).unwrap();
        for i in 0..n {
            let (im2, im1, ip1) = ((i + n - 2) % n, (i + n - 1) % n, (i + 1) % n);
            m.e[i] = w[i] * mass[ip1] * w[ip1];
            m.a[i] = w[im1] * mass[im1] * w[im2];
            m.d[i] = -(w[i] * mass[ip1] * (w[i] + w[ip1]) + mass[i] * w[i] * (w[i] + w[im1]));
            m.b[i] = -(w[im1] * mass[im1] * (w[im1] + w[im2]) + mass[i] * w[im1] * (w[im1] + w[i]));
            m.c[i] = w[i] * w[i] * mass[ip1]
                + mass[i] * (w[i] + w[im1]).powi(2)
                + w[im1] * w[im1] * mass[im1];
            let adv = 0.3 * rng.uniform();
            m.b[i] += adv;
            m.d[i] -= adv;
            m.c[i] += 0.05 + 0.5 * rng.uniform();
        }
        m
    }

    fn check_against_dense(m: &PentadiagonalMatrix, tol: f64) {
        let n = m.len();
        let xs: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin() + 0.5).collect();
        let ys: Vec<f64> = (0..n).map(|i| (i % 7) as f64 - 3.0).collect();
        let (mut fx, mut fy) = (vec![0.0; n], vec![0.0; n]);
        m.bands().mul_vec(&xs, &mut fx);
        m.bands().mul_vec(&ys, &mut fy);
        let [rx, ry] = dense_solve(dense(m), [fx.clone(), fy.clone()]);
        let mut solver = CyclicPentadiagonal::new(n).unwrap();
        let (mut u, mut v) = (fx.clone(), fy.clone());
        solver.solve2(m.bands(), &mut u, &mut v).unwrap();
        let mut single = fx.clone();
        solver.solve(m.bands(), &mut single).unwrap();
        let (mut pair_u, mut pair_v) = (fx, fy);
        let mut other = CyclicPentadiagonal::new(n).unwrap();
        solver
            .solve_pair(
                &mut other,
                (m.bands(), &mut pair_u),
                (m.bands(), &mut pair_v),
            )
            .unwrap();
        let scale = |r: &[f64]| r.iter().fold(1.0_f64, |s, v| s.max(v.abs()));
        let (sx, sy) = (scale(&rx), scale(&ry));
        for i in 0..n {
            assert!(
                (u[i] - rx[i]).abs() <= tol * sx,
                "n={n} i={i}: {} vs {}",
                u[i],
                rx[i]
            );
            assert!(
                (v[i] - ry[i]).abs() <= tol * sy,
                "n={n} i={i}: {} vs {}",
                v[i],
                ry[i]
            );
            assert_eq!(
                single[i], u[i],
                "one and two right-hand sides must agree bit for bit"
            );
            assert_eq!(
                (pair_u[i], pair_v[i]),
                (u[i], v[i]),
                "two systems at once must agree with one at a time bit for bit"
            );
        }
    }

    /// Zero diagonal everywhere, regular: without pivoting the first step divides by zero.
    fn zero_diagonal(n: usize) -> PentadiagonalMatrix {
        let mut m = PentadiagonalMatrix::zeros(n).unwrap();
        for i in 0..n {
            m.a[i] = 1.0;
            m.b[i] = 3.0 + i as f64 * 0.1;
            m.d[i] = -2.0;
            m.e[i] = 0.5;
        }
        m
    }

    #[test]
    fn two_systems_at_once_match_one_at_a_time() {
        // Different matrices and pivot sequences side by side: a zero diagonal (a row
        // interchange at every column) next to a dominant system (none).
        let mut rng = Rng(11);
        for n in [4, 5, 9, 32] {
            let swapping = zero_diagonal(n);
            let dominant = random_matrix(&mut rng, n, true);
            let f: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
            let g: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
            let (mut alone_u, mut alone_v) = (f.clone(), g.clone());
            CyclicPentadiagonal::new(n)
                .unwrap()
                .solve(swapping.bands(), &mut alone_u)
                .unwrap();
            CyclicPentadiagonal::new(n)
                .unwrap()
                .solve(dominant.bands(), &mut alone_v)
                .unwrap();
            let (mut u, mut v) = (f, g);
            CyclicPentadiagonal::new(n)
                .unwrap()
                .solve_pair(
                    &mut CyclicPentadiagonal::new(n).unwrap(),
                    (swapping.bands(), &mut u),
                    (dominant.bands(), &mut v),
                )
                .unwrap();
            assert_eq!(u, alone_u);
            assert_eq!(v, alone_v);
        }
    }

    #[test]
    fn matches_a_dense_solve_on_diagonally_dominant_systems() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        for n in [4, 5, 6, 7, 8, 9, 10, 13, 50, 200, 1000] {
            // Dominance keeps the condition number O(1): agreement to round-off.
            check_against_dense(&random_matrix(&mut rng, n, true), 1e-13);
        }
    }

    #[test]
    fn matches_a_dense_solve_on_non_dominant_regular_systems() {
        let mut rng = Rng(0x2545_F491_4F6C_DD1D);
        for n in [4, 5, 6, 7, 8, 9, 12, 31, 100, 500, 1000] {
            // Condition numbers up to 4e4 here (numpy on the same matrices): 1e-10 is
            // ~25 × cond · ε, room for the round-off of either solver.
            check_against_dense(&biharmonic_like(&mut rng, n), 1e-10);
        }
        for n in [5, 6, 7, 10, 20] {
            // Fully random coefficients with a random-sign diagonal: small sizes only,
            // since random banded matrices become exponentially ill-conditioned with n.
            let m = random_matrix(&mut rng, n, false);
            check_against_dense(&m, 1e-9);
        }
    }

    #[test]
    fn a_near_symmetric_positive_definite_system_needs_no_interchange() {
        // A biharmonic with a small mass and some advection, like the scheme's systems: the
        // pivots tend to 1 and the entries below them to −2, so strict partial pivoting
        // interchanged rows (4 of the 10 columns at n = 12). The threshold does not, and U
        // keeps no fill beyond its second superdiagonal.
        for n in [12, 300, 3000] {
            let mut m = PentadiagonalMatrix::zeros(n).unwrap();
            for i in 0..n {
                let skew = 0.1 * (i as f64 * 0.01).sin();
                (m.a[i], m.b[i], m.c[i]) = (1.0, -4.0 + skew, 6.01);
                (m.d[i], m.e[i]) = (-4.0 - skew, 1.0);
            }
            let mut solver = CyclicPentadiagonal::new(n).unwrap();
            let mut u = vec![1.0; n];
            solver.solve(m.bands(), &mut u).unwrap();
            let filled = solver
                .upper
                .iter()
                .filter(|row| row[3] != 0.0 || row[4] != 0.0);
            assert_eq!(filled.count(), 0, "n = {n}");
        }
    }

    #[test]
    fn interchanges_rows_where_the_diagonal_vanishes() {
        check_against_dense(&zero_diagonal(9), 1e-12);
    }

    #[test]
    fn interchanges_rows_where_the_diagonal_is_tiny_but_not_zero() {
        // Diagonal entries of 1e-9 against entries of 3 and more below. Without
        // interchanges the error is 1.8e-7 already at n = 9; with them it is round-off
        // (1.2e-14 at n = 32, as with strict partial pivoting). Small sizes only: the
        // leading n − 2 block of this matrix grows exponentially ill-conditioned
        // (cond∞ 4.7e3 at n = 32, 1e10 at n = 64, against 37 and 48 for the whole
        // matrix), the limit of the solver's ordering that its notes state.
        for n in [9, 32] {
            let mut m = zero_diagonal(n);
            m.c.fill(1e-9);
            check_against_dense(&m, 1e-12);
        }
    }

    #[test]
    fn refuses_a_solve_whose_border_couplings_explode() {
        // The matrix of the test above is regular and well conditioned at every size
        // (cond∞ 70 at n = 128), its leading block is not (1e29 at n = 128): the solution
        // lost 8 digits at n = 64 and all of them at n = 128 before the check. The last
        // size spans two blocks of BLOCK_ROWS; it trips at the end of the first.
        for n in [64, 128, BLOCK_ROWS + 40] {
            let mut m = zero_diagonal(n);
            m.c.fill(1e-9);
            let mut u = vec![1.0; n];
            match CyclicPentadiagonal::new(n)
                .unwrap()
                .solve(m.bands(), &mut u)
            {
                Err(SolveFailure::BorderCoupling { row, coupling }) => {
                    assert!(
                        row < n - 2 && (coupling > MAX_BORDER_COUPLING || coupling.is_nan()),
                        "n = {n}"
                    )
                }
                other => panic!("n = {n}: {other:?}"),
            }
        }
    }

    #[test]
    fn reports_a_singular_system() {
        // Zero row sums: constants are in the kernel.
        let n = 12;
        let mut m = PentadiagonalMatrix::zeros(n).unwrap();
        m.a.fill(1.0);
        m.b.fill(-4.0);
        m.c.fill(6.0);
        m.d.fill(-4.0);
        m.e.fill(1.0);
        let mut u = vec![1.0; n];
        let solved = CyclicPentadiagonal::new(n)
            .unwrap()
            .solve(m.bands(), &mut u);
        assert!(solved.is_err() || u.iter().any(|x| !x.is_finite() || x.abs() > 1e12));
        let mut zero = PentadiagonalMatrix::zeros(n).unwrap();
        zero.c.fill(1.0);
        zero.c[0] = 0.0;
        let mut u = vec![1.0; n];
        assert_eq!(
            CyclicPentadiagonal::new(n)
                .unwrap()
                .solve(zero.bands(), &mut u),
            Err(SolveFailure::Singular(SingularPivot { row: 0 }))
        );
    }

    #[test]
    fn gauss_seidel_converges_to_the_direct_solution() {
        let mut rng = Rng(7);
        let n = 60;
        let m = random_matrix(&mut rng, n, true);
        let f: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
        let mut direct = f.clone();
        CyclicPentadiagonal::new(n)
            .unwrap()
            .solve(m.bands(), &mut direct)
            .unwrap();
        let mut u = vec![0.0; n];
        let gs = GaussSeidel {
            tol: 1e-14,
            max_sweeps: 10_000,
        };
        let sweeps = gs.solve(m.bands(), &f, &mut u).unwrap();
        assert!(sweeps > 1);
        // Dominance ratio ≥ 1.0: the error contracts at least as fast as the increments.
        for i in 0..n {
            assert!((u[i] - direct[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn gauss_seidel_reports_non_convergence_and_zero_diagonals() {
        let n = 10;
        let mut m = PentadiagonalMatrix::zeros(n).unwrap();
        m.c.fill(1.0);
        m.b.fill(-2.0);
        let f = vec![1.0; n];
        let mut u = vec![0.0; n];
        let gs = GaussSeidel {
            tol: 1e-10,
            max_sweeps: 50,
        };
        assert!(matches!(
            gs.solve(m.bands(), &f, &mut u),
            Err(GaussSeidelFailure::NotConverged { .. })
        ));
        m.c[3] = 0.0;
        assert_eq!(
            gs.solve(m.bands(), &f, &mut u),
            Err(GaussSeidelFailure::ZeroDiagonal(SingularPivot { row: 3 }))
        );
    }
}
