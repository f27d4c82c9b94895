//! The decomposition: slabs of whole cell rows along the last axis.
//!
//! The model's cell list numbers its cells with axis 0 fastest, so a cell row along the last
//! axis is a contiguous run of the serial step's sorted particles, and so is a range of rows:
//! rank r owns rows `bounds[r]..bounds[r + 1]`, and the ranks' particles in rank order are the
//! serial order. The lattice numbers its nodes the same way, so the remeshed nodes of a slab
//! are a contiguous range of the lattice too.

use crate::Failure;
use core::ops::Range;

/// Rows of cells along the last axis, split between ranks as evenly as whole rows allow.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Slabs {
    rows: usize,
    bounds: Vec<usize>,
}

impl Slabs {
    /// `rows` cell rows (each at least the neighbour radius thick) between `ranks` ranks.
    /// Refused when a rank would get no whole row: its slab would be thinner than the support
    /// radius, and its ghosts would have to come from beyond its neighbours.
    pub fn new(rows: usize, ranks: usize, row_width: f64) -> Result<Self, Failure> {
        if ranks == 0 || ranks > rows {
            return Err(Failure::Decomposition {
                ranks,
                limit: rows,
                row_width,
            });
        }
        let bounds = (0..=ranks).map(|r| r * rows / ranks).collect();
        Ok(Slabs { rows, bounds })
    }

    /// Ranks.
    pub fn ranks(&self) -> usize {
        self.bounds.len() - 1
    }

    /// Cell rows in all.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The rows rank `r` owns.
    pub fn owned(&self, r: usize) -> Range<usize> {
        self.bounds[r]..self.bounds[r + 1]
    }

    /// The rank that owns `row`.
    pub fn owner(&self, row: usize) -> usize {
        // bounds is sorted and starts at 0: the last bound not above `row`.
        self.bounds.partition_point(|&b| b <= row) - 1
    }

    /// The rows rank `r` holds copies of: one on each side of its own, periodic (the cell
    /// list's stencil reaches one cell), none that it owns, each once.
    pub fn ghost_rows(&self, r: usize) -> Vec<usize> {
        let own = self.owned(r);
        let below = (own.start + self.rows - 1) % self.rows;
        let above = own.end % self.rows;
        let mut rows = Vec::new();
        for row in [below, above] {
            if !own.contains(&row) && !rows.contains(&row) {
                rows.push(row);
            }
        }
        rows
    }

    /// The ranks that hold particles of `row`, its owner first, each once.
    pub fn holders(&self, row: usize) -> Vec<usize> {
        let owner = self.owner(row);
        let mut ranks = vec![owner];
        for r in 0..self.ranks() {
            if r != owner && self.ghost_rows(r).contains(&row) {
                ranks.push(r);
            }
        }
        ranks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_has_one_owner_and_its_two_neighbours_hold_copies() {
        for rows in 1..12 {
            for ranks in 1..=rows {
                let s = Slabs::new(rows, ranks, 1.0).unwrap();
                let mut seen = vec![0; rows];
                for r in 0..ranks {
                    assert!(!s.owned(r).is_empty());
                    for row in s.owned(r) {
                        seen[row] += 1;
                        assert_eq!(s.owner(row), r);
                    }
                }
                assert!(seen.iter().all(|&n| n == 1));
                for row in 0..rows {
                    // A row's copies are with the ranks whose slab touches it (periodically).
                    let h = s.holders(row);
                    for &r in &h[1..] {
                        let own = s.owned(r);
                        let touches = (own.start + rows - 1) % rows == row || own.end % rows == row;
                        assert!(touches && !own.contains(&row));
                    }
                }
            }
        }
    }

    #[test]
    fn more_ranks_than_rows_is_refused_with_the_limit() {
        let e = Slabs::new(4, 5, 0.25).unwrap_err();
        assert_eq!(
            e.to_string(),
            "5 ranks leave a rank a slab thinner than the neighbour radius: this run's cells \
             (0.25 thick) allow at most 4 ranks"
        );
    }
}
