//! Polygons as pixels: which pixel centres a region of polygons covers, by scan lines, in
//! time linear in the polygons' edges, the rows they span and the pixels they cover (not in
//! the image's size, as a pass over every pixel per polygon would be).
//!
//! The polygons are given in pixel positions `(row, col)`; pixel `(i, j)` is the point
//! `(i, j)`. A pixel centre is inside a polygon by the even–odd rule, ties decided so that
//! every centre is decided once and the same way wherever the polygon starts: an edge
//! crosses the rows `low ≤ row < high` between its ends' rows (a horizontal edge crosses
//! none, a vertex on a row is counted once), a row's crossings are sorted and paired, and a
//! centre counts if it lies in a pair's closed interval — a centre exactly on a crossing of
//! its row is inside (and inside a hole, so not in the polygon).

use std::ops::Range;

use crate::error::{Error, Result};

/// A polygon with the holes cut out of it: node ranges into the arrays of positions.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PolygonRings {
    /// The outer ring.
    pub outer: Range<usize>,
    /// The rings of its holes.
    pub holes: Vec<Range<usize>>,
}

/// The pixels of `row` from `start` to `end` (excluded).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Span {
    row: usize,
    start: usize,
    end: usize,
}

/// An image of `rows × cols` pixels, row-major: 0 outside every polygon, `k + 1` at the
/// pixel centres inside the outer ring of `polygons[k]` and inside none of its holes (a
/// later polygon wins where two cover a centre). `row` and `col` hold the rings' nodes;
/// each ring closes back to its first node.
pub fn label_polygons(
    rows: usize,
    cols: usize,
    row: &[f64],
    col: &[f64],
    polygons: &[PolygonRings],
) -> Result<Vec<i32>> {
    if row.len() != col.len() {
        return Err(Error::Unsupported(format!(
            "{} rows but {} columns of positions: give one (row, col) pair per node",
            row.len(),
            col.len()
        )));
    }
    let pixels = rows
        .checked_mul(cols)
        .filter(|&n| n <= isize::MAX as usize / 4)
        .ok_or_else(|| {
            Error::Unsupported(format!(
                "an image of {rows} × {cols} pixels is too large to label"
            ))
        })?;
    let last = i32::try_from(polygons.len()).map_err(|_| {
        Error::Unsupported(format!(
            "{} polygons do not fit the labels of one image",
            polygons.len()
        ))
    })?;
    for ring in polygons
        .iter()
        .flat_map(|p| std::iter::once(&p.outer).chain(&p.holes))
    {
        if ring.start > ring.end || ring.end > row.len() {
            return Err(Error::Unsupported(format!(
                "a ring of nodes {}..{} does not lie within the {} nodes given",
                ring.start,
                ring.end,
                row.len()
            )));
        }
        if let Some(i) = ring
            .clone()
            .find(|&i| !(row[i].is_finite() && col[i].is_finite()))
        {
            return Err(Error::Unsupported(format!(
                "node {i} lies at (row, col) = ({}, {}): a polygon's positions must be finite",
                row[i], col[i]
            )));
        }
    }
    let mut labels = vec![0; pixels];
    // Which polygon last covered a pixel, less its holes: polygon k's own pixels are those
    // still marked k + 1 after its holes are cleared, whatever earlier polygons marked.
    let mut mark = vec![0; pixels];
    let mut scan = Scan::default();
    for (label, polygon) in (1..=last).zip(polygons) {
        let outer = scan.spans(rows, cols, row, col, &polygon.outer).to_vec();
        for span in &outer {
            mark[span.row * cols + span.start..span.row * cols + span.end].fill(label);
        }
        for hole in &polygon.holes {
            for span in scan.spans(rows, cols, row, col, hole) {
                mark[span.row * cols + span.start..span.row * cols + span.end].fill(0);
            }
        }
        for span in &outer {
            let pixels = span.row * cols + span.start..span.row * cols + span.end;
            for (l, &m) in labels[pixels.clone()].iter_mut().zip(&mark[pixels]) {
                if m == label {
                    *l = label;
                }
            }
        }
    }
    Ok(labels)
}

/// The buffers of one ring's scan, kept from ring to ring.
#[derive(Debug, Default)]
struct Scan {
    crossings: Vec<(usize, f64)>,
    spans: Vec<Span>,
}

impl Scan {
    /// The spans of the pixel centres inside the ring of nodes `ring`, row by row.
    fn spans(
        &mut self,
        rows: usize,
        cols: usize,
        row: &[f64],
        col: &[f64],
        ring: &Range<usize>,
    ) -> &[Span] {
        self.crossings.clear();
        self.spans.clear();
        let Some(last) = ring.end.checked_sub(1).filter(|&l| l >= ring.start) else {
            return &self.spans;
        };
        let first_row = |r: f64| r.ceil().clamp(0.0, rows as f64) as usize;
        let mut previous = last;
        for i in ring.clone() {
            let (r0, c0, r1, c1) = (row[previous], col[previous], row[i], col[i]);
            previous = i;
            for j in first_row(r0.min(r1))..first_row(r0.max(r1)) {
                // The crossing of row j, as (r − r0)·(c1 − c0)/(r1 − r0) from the edge's start.
                let c = c0 + (j as f64 - r0) * (c1 - c0) / (r1 - r0);
                self.crossings.push((j, c));
            }
        }
        self.crossings
            .sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let column = |c: f64| c.clamp(0.0, cols as f64) as usize;
        // Every row is crossed an even number of times: each crossing going up is matched by
        // one going down, under the half-open rule.
        for pair in self.crossings.chunks_exact(2) {
            let ((j, a), (_, b)) = (pair[0], pair[1]);
            let (start, end) = (column(a.ceil()), column(b.floor() + 1.0));
            if start < end {
                self.spans.push(Span { row: j, start, end });
            }
        }
        &self.spans
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The centres inside the ring `(row, col)` by the rule itself, pixel by pixel: a centre
    /// on a crossing of its row is inside, else one with an odd number of crossings before it.
    fn brute_force(rows: usize, cols: usize, row: &[f64], col: &[f64]) -> Vec<bool> {
        let n = row.len();
        let mut inside = vec![false; rows * cols];
        for j in 0..rows {
            let r = j as f64;
            let crossings: Vec<f64> = (0..n)
                .filter_map(|i| {
                    let k = (i + 1) % n;
                    let (lo, hi) = (row[i].min(row[k]), row[i].max(row[k]));
                    (lo <= r && r < hi)
                        .then(|| col[i] + (r - row[i]) * (col[k] - col[i]) / (row[k] - row[i]))
                })
                .collect();
            for i in 0..cols {
                let c = i as f64;
                let before = crossings.iter().filter(|&&x| x < c).count();
                inside[j * cols + i] = crossings.contains(&c) || before % 2 == 1;
            }
        }
        inside
    }

    fn one(rows: usize, cols: usize, row: &[f64], col: &[f64]) -> Vec<i32> {
        let ring = PolygonRings {
            outer: 0..row.len(),
            holes: vec![],
        };
        label_polygons(rows, cols, row, col, &[ring]).unwrap()
    }

    #[test]
    fn a_square_on_the_pixel_centres_covers_its_edges() {
        // Rows 1 to 3, columns 2 to 5: the centres on its left and right edges are inside; of
        // its top and bottom rows only the first, as an edge crosses the rows low ≤ row < high.
        let labels = one(5, 8, &[1.0, 1.0, 3.0, 3.0], &[2.0, 5.0, 5.0, 2.0]);
        let inside: Vec<usize> = (0..40).filter(|&p| labels[p] == 1).collect();
        let expected: Vec<usize> = (1..3)
            .flat_map(|j| (2..=5).map(move |i| j * 8 + i))
            .collect();
        assert_eq!(inside, expected);
    }

    #[test]
    fn random_polygons_match_the_rule_pixel_by_pixel() {
        // Star polygons with nodes on pixel centres and half pixels, so that centres fall on
        // edges and vertices, some reaching past the image.
        let mut state = 12345_u64;
        let mut random = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1_u64 << 53) as f64
        };
        for _ in 0..200 {
            let n = 3 + (random() * 30.0) as usize;
            let mut angles: Vec<f64> = (0..n).map(|_| random() * std::f64::consts::TAU).collect();
            angles.sort_by(f64::total_cmp);
            let (mut row, mut col) = (vec![], vec![]);
            for a in angles {
                let radius = 1.0 + random() * 14.0;
                row.push((2.0 * (10.0 + radius * a.sin())).round() / 2.0);
                col.push((2.0 * (12.0 + radius * a.cos())).round() / 2.0);
            }
            let labels = one(20, 24, &row, &col);
            let expected = brute_force(20, 24, &row, &col);
            let got: Vec<bool> = labels.iter().map(|&l| l == 1).collect();
            assert_eq!(got, expected, "{row:?} {col:?}");
        }
    }

    #[test]
    fn holes_are_cut_from_their_polygon_and_islands_in_them_keep_their_label() {
        // A 10 × 10 square with a 6 × 6 hole and a 2 × 2 island in the hole; the island comes
        // first, so the square, labelled after it, must not cover it.
        let row = [
            4.0, 4.0, 6.0, 6.0, // island
            0.0, 0.0, 10.0, 10.0, // outer
            2.0, 8.0, 8.0, 2.0, // hole (clockwise)
        ];
        let col = [4.0, 6.0, 6.0, 4.0, 0.0, 10.0, 10.0, 0.0, 2.0, 2.0, 8.0, 8.0];
        let polygons = [
            PolygonRings {
                outer: 0..4,
                holes: vec![],
            },
            PolygonRings {
                outer: 4..8,
                holes: std::iter::once(8..12).collect(),
            },
        ];
        let labels = label_polygons(12, 12, &row, &col, &polygons).unwrap();
        let count = |l: i32| labels.iter().filter(|&&v| v == l).count();
        // The island: rows 4, 5 by columns 4..=6. The square: rows 0..10 by columns 0..=10,
        // less the hole's rows 2..8 by columns 2..=8.
        assert_eq!(count(1), 2 * 3);
        assert_eq!(count(2), 10 * 11 - 6 * 7);
        assert_eq!(labels[4 * 12 + 4], 1);
        assert_eq!(labels[3 * 12 + 5], 0);
        assert_eq!(labels[12 + 5], 2);
    }

    #[test]
    fn refuses_rings_past_the_nodes_and_mismatched_arrays() {
        let ring = |outer| PolygonRings {
            outer,
            holes: vec![],
        };
        assert!(label_polygons(4, 4, &[0.0; 4], &[0.0; 4], &[ring(0..5)]).is_err());
        assert!(label_polygons(4, 4, &[0.0; 4], &[0.0; 3], &[ring(0..3)]).is_err());
        let nan = [0.0, f64::NAN, 1.0, 1.0];
        assert!(label_polygons(4, 4, &nan, &[0.0; 4], &[ring(0..4)]).is_err());
        assert_eq!(
            label_polygons(4, 4, &[0.0; 4], &[0.0; 4], &[]).unwrap(),
            vec![0; 16]
        );
    }
}
