//! Fallible allocation of the steppers' and solvers' workspaces.
//!
//! A workspace is allocated once, when a stepper or solver is made, and holds a few dozen
//! arrays of n values: at 3·10⁷ nodes that is gigabytes. `vec!` aborts the whole process
//! when the allocator refuses (`memory allocation of … bytes failed`, SIGABRT, the Python
//! interpreter with it); these return [`Error::OutOfMemory`] naming the size instead.

use crate::error::{Error, Result};

/// `n` copies of `value`.
pub fn filled<T: Clone>(n: usize, value: T) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| Error::OutOfMemory {
        bytes: n.saturating_mul(std::mem::size_of::<T>()),
    })?;
    v.resize(n, value);
    Ok(v)
}

/// `n` zeros.
pub fn zeros(n: usize) -> Result<Vec<f64>> {
    filled(n, 0.0)
}

/// A copy of `values`.
pub fn copied(values: &[f64]) -> Result<Vec<f64>> {
    let mut v = filled(values.len(), 0.0)?;
    v.copy_from_slice(values);
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refused_allocation_is_an_error_naming_its_size() {
        // 8 PiB: the allocator refuses at once, without touching memory.
        let n = 1 << 50;
        match zeros(n) {
            Err(Error::OutOfMemory { bytes }) => assert_eq!(bytes, n * 8),
            other => panic!("{other:?}"),
        }
        assert_eq!(copied(&[1.0, 2.0]).unwrap(), [1.0, 2.0]);
        assert_eq!(filled(3, [0.0; 2]).unwrap().len(), 3);
    }
}
