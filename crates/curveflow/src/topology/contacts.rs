//! Where two parts of a region's boundary touch: pairs of segments that cross, or come
//! closer than a threshold tied to their own lengths, found with a spatial hash.
//!
//! Every segment is entered into the cells (of a widened segment's size) that its bounding
//! box, widened by half its threshold, covers; two segments are compared only in the one
//! cell that holds the lower-left corner of the overlap of their widened boxes, so each pair
//! is tested once. The entries are sorted by cell, so the grid needs no memory for the empty
//! space of the domain; a cell holds a few segments for the near-uniform spacing that
//! redistribution keeps. The buffers are kept from call to call.

/// The boundary as one array of nodes: curve `c` is nodes `start[c] .. start[c] + len[c]`,
/// each closed (its last node joins its first).
#[derive(Debug, Clone, Copy)]
pub struct Layout<'a> {
    /// x of every node, curve after curve.
    pub x: &'a [f64],
    /// y of every node.
    pub y: &'a [f64],
    /// First node of each curve.
    pub start: &'a [usize],
    /// Nodes of each curve.
    pub len: &'a [usize],
}

impl Layout<'_> {
    /// The node after `node`, which lies on curve `curve`.
    pub fn next(&self, curve: usize, node: usize) -> usize {
        if node + 1 == self.start[curve] + self.len[curve] {
            self.start[curve]
        } else {
            node + 1
        }
    }
}

/// Two segments, each named by its first node, that cross or come close.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// First node of one segment (global index into the [`Layout`]).
    pub a: usize,
    /// First node of the other.
    pub b: usize,
    /// Curves of `a` and `b`.
    pub curves: (usize, usize),
    /// Their distance (0 when they cross).
    pub distance: f64,
    /// Whether they cross (or touch).
    pub crossing: bool,
    /// Mean length of the two segments, which the contact distance is a fraction of.
    pub spacing: f64,
}

impl Contact {
    /// Whether the two segments touch at a contact distance of `theta` spacings.
    pub fn within(&self, theta: f64) -> bool {
        self.crossing || self.distance < theta * self.spacing
    }
}

#[derive(Debug, Clone, Copy)]
struct Entry {
    segment: u32,
    curve: u32,
    cx: i64,
    cy: i64,
}

/// The search's buffers and its last result.
#[derive(Debug, Default)]
pub struct ContactFinder {
    entries: Vec<Entry>,
    contacts: Vec<Contact>,
    shortest: f64,
}

/// Widened bounding box of the segment from `a` to `b`.
fn widened(layout: &Layout<'_>, a: usize, b: usize, reach: f64) -> [f64; 4] {
    let (x, y) = (layout.x, layout.y);
    [
        x[a].min(x[b]) - reach,
        y[a].min(y[b]) - reach,
        x[a].max(x[b]) + reach,
        y[a].max(y[b]) + reach,
    ]
}

impl ContactFinder {
    /// Contacts of non-neighbouring segments of `layout`: segments of one curve whose first
    /// nodes are at most `exclude` places apart along it are neighbours, which touch only by
    /// crossing (a fold of a segment between them, where nodes overtook each other at a
    /// shock) and only if they are not consecutive. Two segments of lengths `h1`, `h2` are
    /// in contact when they cross or touch, or when their distance is below
    /// `theta · (h1 + h2) / 2`; `theta = 0` finds crossings and touches only.
    pub fn find(&mut self, layout: &Layout<'_>, theta: f64, exclude: usize) -> &[Contact] {
        self.contacts.clear();
        self.entries.clear();
        let n = layout.x.len();
        if n == 0 {
            return &self.contacts;
        }
        let mut total = 0.0;
        self.shortest = f64::INFINITY;
        for c in 0..layout.start.len() {
            for a in layout.start[c]..layout.start[c] + layout.len[c] {
                let b = layout.next(c, a);
                let h = distance(layout.x[b] - layout.x[a], layout.y[b] - layout.y[a]);
                total += h;
                self.shortest = self.shortest.min(h);
            }
        }
        // Cells of a widened segment's size, so that most segments fall in one to four.
        let cell = (1.0 + theta) * total / n as f64;
        let inv = 1.0 / cell;
        for c in 0..layout.start.len() {
            for a in layout.start[c]..layout.start[c] + layout.len[c] {
                let b = layout.next(c, a);
                let h = distance(layout.x[b] - layout.x[a], layout.y[b] - layout.y[a]);
                let [x0, y0, x1, y1] = widened(layout, a, b, 0.5 * theta * h);
                let (i0, i1) = ((x0 * inv).floor() as i64, (x1 * inv).floor() as i64);
                let (j0, j1) = ((y0 * inv).floor() as i64, (y1 * inv).floor() as i64);
                for cx in i0..=i1 {
                    for cy in j0..=j1 {
                        self.entries.push(Entry {
                            segment: a as u32,
                            curve: c as u32,
                            cx,
                            cy,
                        });
                    }
                }
            }
        }
        // Entries of one cell next to each other: a sort of nearly ordered runs (a curve
        // passes from cell to neighbouring cell), which reads and writes memory in order, where
        // a hashed table was read at random (five times slower at 10^6 nodes).
        self.entries.sort_unstable_by_key(|e| (e.cx, e.cy));
        let mut first = 0;
        while first < self.entries.len() {
            let cell = (self.entries[first].cx, self.entries[first].cy);
            let mut end = first + 1;
            while end < self.entries.len() && (self.entries[end].cx, self.entries[end].cy) == cell {
                end += 1;
            }
            for i in first..end {
                for j in i + 1..end {
                    let (e, f) = (self.entries[i], self.entries[j]);
                    if let Some(contact) = test_pair(layout, e, f, theta, exclude, inv) {
                        self.contacts.push(contact);
                    }
                }
            }
            first = end;
        }
        &self.contacts
    }

    /// The shortest segment of the last search's layout.
    pub fn shortest(&self) -> f64 {
        self.shortest
    }
}

/// Whether some segment of the closed polygon `(x, y)` crosses the segment two places on: a
/// fold, left where nodes overtook each other (at a shock of a pure force), which the
/// contact search sees but the test of [`crate::RegionStepper`]'s skipped steps must not miss.
pub fn has_fold(x: &[f64], y: &[f64]) -> bool {
    let n = x.len();
    let at = |i: usize| (x[i], y[i]);
    let crosses =
        |i: usize, j: usize, k: usize, l: usize| segments_cross([at(i), at(j)], [at(k), at(l)]);
    // The segments that wrap around node 0 apart, so that the loop needs no remainders.
    (0..n - 3).any(|i| crosses(i, i + 1, i + 2, i + 3))
        || crosses(n - 3, n - 2, n - 1, 0)
        || crosses(n - 2, n - 1, 0, 1)
        || crosses(n - 1, 0, 1, 2)
}

fn test_pair(
    layout: &Layout<'_>,
    e: Entry,
    f: Entry,
    theta: f64,
    exclude: usize,
    inv: f64,
) -> Option<Contact> {
    let (a, b) = (e.segment as usize, f.segment as usize);
    let (ca, cb) = (e.curve as usize, f.curve as usize);
    let mut neighbours = false;
    if ca == cb {
        let (p, q) = (a - layout.start[ca], b - layout.start[ca]);
        let d = p.abs_diff(q);
        let d = d.min(layout.len[ca] - d);
        if d <= 1 {
            return None;
        }
        neighbours = d <= exclude;
    }
    let (a1, b1) = (layout.next(ca, a), layout.next(cb, b));
    let (x, y) = (layout.x, layout.y);
    let ha = distance(x[a1] - x[a], y[a1] - y[a]);
    let hb = distance(x[b1] - x[b], y[b1] - y[b]);
    let ra = widened(layout, a, a1, 0.5 * theta * ha);
    let rb = widened(layout, b, b1, 0.5 * theta * hb);
    if ra[0] > rb[2] || rb[0] > ra[2] || ra[1] > rb[3] || rb[1] > ra[3] {
        return None;
    }
    // Compared only in the cell of the overlap's lower-left corner.
    let corner = (
        (ra[0].max(rb[0]) * inv).floor() as i64,
        (ra[1].max(rb[1]) * inv).floor() as i64,
    );
    if corner != (e.cx, e.cy) {
        return None;
    }
    let p = [(x[a], y[a]), (x[a1], y[a1])];
    let q = [(x[b], y[b]), (x[b1], y[b1])];
    let crossing = segments_cross(p, q);
    if neighbours && !crossing {
        return None;
    }
    let distance = if crossing {
        0.0
    } else {
        segment_distance(p, q)
    };
    (crossing || distance < 0.5 * theta * (ha + hb) || distance == 0.0).then_some(Contact {
        a,
        b,
        curves: (ca, cb),
        distance,
        crossing: crossing || distance == 0.0,
        spacing: 0.5 * (ha + hb),
    })
}

/// `|(dx, dy)|`. Not `hypot`, which guards against overflow at a cost (a search spent a
/// third of its time in it): a curve's coordinates are within ±[`crate::Curve::MAX_COORDINATE`]
/// = ±1e150, so the squares of their differences stay far below `f64::MAX`.
fn distance(dx: f64, dy: f64) -> f64 {
    (dx * dx + dy * dy).sqrt()
}

fn orient(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> f64 {
    (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
}

/// Whether the two segments cross properly (each one's ends on opposite sides of the other).
fn segments_cross(p: [(f64, f64); 2], q: [(f64, f64); 2]) -> bool {
    let (d1, d2) = (orient(q[0], q[1], p[0]), orient(q[0], q[1], p[1]));
    let (d3, d4) = (orient(p[0], p[1], q[0]), orient(p[0], p[1], q[1]));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

fn point_segment_distance(p: (f64, f64), s: [(f64, f64); 2]) -> f64 {
    let (dx, dy) = (s[1].0 - s[0].0, s[1].1 - s[0].1);
    let length2 = dx * dx + dy * dy;
    let t = if length2 > 0.0 {
        (((p.0 - s[0].0) * dx + (p.1 - s[0].1) * dy) / length2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    distance(p.0 - s[0].0 - t * dx, p.1 - s[0].1 - t * dy)
}

/// Distance of two segments that do not cross: the least of the four end-to-segment ones.
fn segment_distance(p: [(f64, f64); 2], q: [(f64, f64); 2]) -> f64 {
    point_segment_distance(p[0], q)
        .min(point_segment_distance(p[1], q))
        .min(point_segment_distance(q[0], p))
        .min(point_segment_distance(q[1], p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    fn two_circles(distance: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        let c = shapes::circle(n, 1.0);
        let mut x: Vec<f64> = c.x().to_vec();
        let mut y: Vec<f64> = c.y().to_vec();
        x.extend(c.x().iter().map(|v| v + distance));
        y.extend_from_slice(c.y());
        (x, y)
    }

    #[test]
    fn circles_apart_have_no_contact_and_close_ones_touch_where_they_face() {
        let n = 200;
        let h = 2.0 * std::f64::consts::PI / n as f64;
        let mut finder = ContactFinder::default();
        let (x, y) = two_circles(2.0 + 0.6 * h, n);
        let layout = Layout {
            x: &x,
            y: &y,
            start: &[0, n],
            len: &[n, n],
        };
        assert!(finder.find(&layout, 0.5, 2).is_empty());
        let (x, y) = two_circles(2.0 + 0.3 * h, n);
        let layout = Layout {
            x: &x,
            y: &y,
            ..layout
        };
        let contacts = finder.find(&layout, 0.5, 2).to_vec();
        assert!(!contacts.is_empty());
        for c in &contacts {
            // The segment of the left circle, then the right's.
            let (left, right) = if c.curves == (0, 1) {
                (c.a, c.b)
            } else {
                (c.b, c.a)
            };
            assert_eq!(c.curves.0 + c.curves.1, 1);
            assert!(x[left] > 0.99 && x[right] < 1.01 + 0.3 * h && c.distance < 0.5 * h);
        }
        // Overlapping circles cross at two points, whatever the threshold.
        let (x, y) = two_circles(1.5, n);
        let layout = Layout {
            x: &x,
            y: &y,
            ..layout
        };
        let crossings = finder.find(&layout, 0.0, 1);
        assert_eq!(crossings.iter().filter(|c| c.crossing).count(), 2);
    }

    #[test]
    fn a_simple_curve_has_no_self_contact_and_a_figure_eight_crosses_once() {
        let mut finder = ContactFinder::default();
        for curve in [shapes::circle(1000, 1.0), shapes::ellipse(500, 2.0, 0.5)] {
            let n = curve.len();
            let layout = Layout {
                x: curve.x(),
                y: curve.y(),
                start: &[0],
                len: &[n],
            };
            assert!(finder.find(&layout, 0.5, 2).is_empty());
        }
        let eight = shapes::figure_eight(101, 1.35);
        let layout = Layout {
            x: eight.x(),
            y: eight.y(),
            start: &[0],
            len: &[101],
        };
        assert_eq!(finder.find(&layout, 0.0, 1).len(), 1);
    }
}
