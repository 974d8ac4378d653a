//! Where two parts of a region's boundary touch: pairs of segments that cross, or come
//! closer than a threshold tied to their own lengths, found with a spatial hash.
//!
//! Every segment is entered into the cells (of a widened segment's size, or two for a search
//! whose contacts may come in any order) that its bounding box, widened by half its
//! threshold, covers; two segments are compared only in the one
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

/// The cells of [`ContactFinder::find_any_order`], in widened segments.
const ANY_ORDER_CELL: f64 = 2.0;

/// One segment in one cell. Its size (24 bytes) is part of `find`'s order: the standard
/// library's unstable sort takes another small sort for elements of 16 bytes or less.
#[derive(Debug, Clone, Copy, Default)]
struct Entry {
    segment: u32,
    curve: u32,
    cx: i64,
    cy: i64,
}

const _: () = assert!(std::mem::size_of::<Entry>() == 24);

/// One segment in one cell of [`ContactFinder::find_any_order`]: the cell as its packed
/// offset, which the radix sort reads as it is stored.
#[derive(Debug, Clone, Copy, Default)]
struct Slot {
    cell: u64,
    segment: u32,
    curve: u32,
}

/// Calls `enter(segment, curve, cx, cy)` for every cell that a segment's widened box covers,
/// segment after segment along the layout.
fn covered_cells(
    layout: &Layout<'_>,
    segments: &[Segment],
    mut enter: impl FnMut(u32, u32, i64, i64),
) {
    for c in 0..layout.start.len() {
        for a in layout.start[c]..layout.start[c] + layout.len[c] {
            let [i0, j0, i1, j1] = segments[a].cells;
            for cx in i0..=i1 {
                for cy in j0..=j1 {
                    enter(a as u32, c as u32, cx, cy);
                }
            }
        }
    }
}

/// Calls `test` on every pair of `items` (sorted by `cell`) in one cell, in their order there.
fn in_cells<T: Copy, K: PartialEq>(
    items: &[T],
    cell: impl Fn(&T) -> K,
    mut test: impl FnMut(T, T),
) {
    let mut first = 0;
    while first < items.len() {
        let here = cell(&items[first]);
        let mut end = first + 1;
        while end < items.len() && cell(&items[end]) == here {
            end += 1;
        }
        for i in first..end {
            for j in i + 1..end {
                test(items[i], items[j]);
            }
        }
        first = end;
    }
}

/// What the search reads of a segment more than once: its length, its widened bounding box
/// and the range of cells that box covers (`[i0, j0, i1, j1]`).
#[derive(Debug, Clone, Copy, Default)]
struct Segment {
    length: f64,
    bounds: [f64; 4],
    cells: [i64; 4],
}

/// The search's buffers and its last result.
#[derive(Debug, Default)]
pub struct ContactFinder {
    segments: Vec<Segment>,
    entries: Vec<Entry>,
    slots: Vec<Slot>,
    /// The radix sort's second buffer and its counts of each digit.
    slot_scratch: Vec<Slot>,
    counts: Vec<usize>,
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
    ///
    /// The contacts come cell after cell, and within a cell in the order the standard
    /// library's unstable sort leaves its segments: the reconnection's choice among equally
    /// near pairs (two segments that meet a third at their common node) follows this order,
    /// so the regions' runs depend on it.
    pub fn find(&mut self, layout: &Layout<'_>, theta: f64, exclude: usize) -> &[Contact] {
        self.search(layout, theta, exclude, Order::Reconnection)
    }

    /// The contacts [`ContactFinder::find`] finds, in an order of its own, for a caller that
    /// looks at them as a set (the nearest, whether one is within a distance): a radix sort
    /// of larger cells, which makes the search two to three times as fast as the comparison
    /// sort that gives `find`'s order (BENCHMARKS.md). Within a cell the segments come in
    /// their order along the layout.
    pub fn find_any_order(
        &mut self,
        layout: &Layout<'_>,
        theta: f64,
        exclude: usize,
    ) -> &[Contact] {
        self.search(layout, theta, exclude, Order::Any)
    }

    fn search(
        &mut self,
        layout: &Layout<'_>,
        theta: f64,
        exclude: usize,
        order: Order,
    ) -> &[Contact] {
        self.contacts.clear();
        let n = layout.x.len();
        if n == 0 {
            return &self.contacts;
        }
        self.segments.resize(n, Segment::default());
        let mut total = 0.0;
        self.shortest = f64::INFINITY;
        for c in 0..layout.start.len() {
            for a in layout.start[c]..layout.start[c] + layout.len[c] {
                let b = layout.next(c, a);
                let h = distance(layout.x[b] - layout.x[a], layout.y[b] - layout.y[a]);
                self.segments[a].length = h;
                total += h;
                self.shortest = self.shortest.min(h);
            }
        }
        // Cells of a widened segment's size, so that most segments fall in one to four; of
        // two for a search in any order, whose cells' order is free: half the entries a
        // segment and a quarter of the cells, so that the radix sort takes one pass where it
        // took two, while the pairs that cost (those near enough for the distance test) are
        // the same whatever the cells (BENCHMARKS.md: 1.3-1.7 times as fast).
        let widths = match order {
            Order::Reconnection => 1.0,
            Order::Any => ANY_ORDER_CELL,
        };
        let inv = 1.0 / (widths * (1.0 + theta) * total / n as f64);
        let mut range = [i64::MAX, i64::MAX, i64::MIN, i64::MIN];
        for c in 0..layout.start.len() {
            for a in layout.start[c]..layout.start[c] + layout.len[c] {
                let segment = &mut self.segments[a];
                let bounds = widened(layout, a, layout.next(c, a), 0.5 * theta * segment.length);
                segment.bounds = bounds;
                segment.cells = bounds.map(|v| floor_to_i64(v * inv));
                range[0] = range[0].min(segment.cells[0]);
                range[1] = range[1].min(segment.cells[1]);
                range[2] = range[2].max(segment.cells[2]);
                range[3] = range[3].max(segment.cells[3]);
            }
        }
        // Entries of one cell next to each other, sorted by their offset from the lowest cell
        // column after column where the range of cells allows (anything short of some 10^9
        // segment lengths of extent in both directions at once), else by the pair `(cx, cy)`.
        // The two compare alike, so the comparison sort leaves the cells' segments in the
        // same order either way; the one number is what the radix sort needs, stored with
        // each segment of a search in any order (a slot, two thirds of an entry's bytes, which
        // is what the radix sort moves) and computed again of an entry's cell. Sorting reads
        // and writes memory in order, where a hashed table was read at random (five times
        // slower at 10^6 nodes).
        let [x0, y0, x1, y1] = range;
        let (width, height) = (
            x1.abs_diff(x0).checked_add(1),
            y1.abs_diff(y0).checked_add(1),
        );
        let packed = match (width, height) {
            (Some(w), Some(h)) => w.checked_mul(h).map(|cells| (h, cells)),
            _ => None,
        };
        let segments = &self.segments;
        let contacts = &mut self.contacts;
        match (order, packed) {
            (Order::Any, Some((h, cells))) => {
                let offset = |cx: i64, cy: i64| cx.abs_diff(x0) * h + cy.abs_diff(y0);
                self.slots.clear();
                covered_cells(layout, segments, |segment, curve, cx, cy| {
                    self.slots.push(Slot {
                        cell: offset(cx, cy),
                        segment,
                        curve,
                    });
                });
                let sort = RadixSort {
                    scratch: &mut self.slot_scratch,
                    counts: &mut self.counts,
                };
                sort.run(&mut self.slots, cells - 1);
                in_cells(
                    &self.slots,
                    |s| s.cell,
                    |e, f| {
                        let at = |corner: (i64, i64)| offset(corner.0, corner.1) == e.cell;
                        let pair = ((e.segment, e.curve), (f.segment, f.curve));
                        contacts.extend(test_pair(layout, segments, pair, at, theta, exclude));
                    },
                );
            }
            _ => {
                self.entries.clear();
                covered_cells(layout, segments, |segment, curve, cx, cy| {
                    self.entries.push(Entry {
                        segment,
                        curve,
                        cx,
                        cy,
                    });
                });
                match packed {
                    Some((h, _)) => self
                        .entries
                        .sort_unstable_by_key(|e| e.cx.abs_diff(x0) * h + e.cy.abs_diff(y0)),
                    None => self.entries.sort_unstable_by_key(|e| (e.cx, e.cy)),
                }
                in_cells(
                    &self.entries,
                    |e| (e.cx, e.cy),
                    |e, f| {
                        let at = |corner: (i64, i64)| corner == (e.cx, e.cy);
                        let pair = ((e.segment, e.curve), (f.segment, f.curve));
                        contacts.extend(test_pair(layout, segments, pair, at, theta, exclude));
                    },
                );
            }
        }
        &self.contacts
    }

    /// The contacts the last search found, as it gave them.
    pub fn last(&self) -> &[Contact] {
        &self.contacts
    }

    /// The shortest segment of the last search's layout.
    pub fn shortest(&self) -> f64 {
        self.shortest
    }
}

/// Which order of the contacts a search gives.
#[derive(Debug, Clone, Copy)]
enum Order {
    /// [`ContactFinder::find`]'s.
    Reconnection,
    /// Any, as the fastest sort leaves them.
    Any,
}

/// A least-significant-digit radix sort, which keeps equal keys in the order they come, in
/// digits of about log2(entries) bits (8 to 16): a pass's counts cost no more than its
/// entries, and the few hundred cells of a small region take one pass.
struct RadixSort<'a> {
    scratch: &'a mut Vec<Slot>,
    counts: &'a mut Vec<usize>,
}

impl RadixSort<'_> {
    /// Sorts `entries` by their cells, which are at most `largest`.
    fn run(self, entries: &mut Vec<Slot>, largest: u64) {
        let key = |e: &Slot| e.cell;
        let bits = u64::BITS - largest.leading_zeros();
        let widest = (usize::BITS - entries.len().leading_zeros()).clamp(8, 16);
        let passes = bits.div_ceil(widest) as usize;
        if passes == 0 {
            return;
        }
        let digit_bits = bits.div_ceil(passes as u32);
        let (buckets, mask) = (1 << digit_bits, (1u64 << digit_bits) - 1);
        let digit =
            |e: &Slot, pass: usize| ((key(e) >> (pass as u32 * digit_bits)) & mask) as usize;
        // Every pass's counts in one reading of the entries. The buffers are sized for any
        // key of as many entries (the cells' range changes from step to step), and the two
        // entry buffers alike, as they trade places: a step allocates nothing.
        let counts = self.counts;
        counts.clear();
        counts.reserve((u64::BITS.div_ceil(widest) as usize) << widest);
        counts.resize(passes * buckets, 0);
        for e in entries.iter() {
            let k = key(e);
            for pass in 0..passes {
                counts[pass * buckets + ((k >> (pass as u32 * digit_bits)) & mask) as usize] += 1;
            }
        }
        let scratch = self.scratch;
        scratch.reserve(entries.capacity().saturating_sub(scratch.len()));
        scratch.resize(entries.len(), Slot::default());
        for (pass, counts) in counts.chunks_exact_mut(buckets).enumerate() {
            if counts.contains(&entries.len()) {
                continue;
            }
            let mut sum = 0;
            for c in counts.iter_mut() {
                (*c, sum) = (sum, sum + *c);
            }
            for e in entries.iter() {
                let d = digit(e, pass);
                scratch[counts[d]] = *e;
                counts[d] += 1;
            }
            std::mem::swap(entries, scratch);
        }
    }
}

/// `v.floor() as i64` (saturating, 0 for NaN) without the library call that `floor` is on
/// x86-64's baseline (5 % of a search): the truncation, one less below a negative non-integer.
fn floor_to_i64(v: f64) -> i64 {
    let t = v as i64;
    if (t as f64) > v {
        t.saturating_sub(1)
    } else {
        t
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

/// The contact of the segments `(a, curve of a)` and `(b, curve of b)` of one cell, if they
/// are in contact and their cell is where the pair is tested (`at` the corner cell).
fn test_pair(
    layout: &Layout<'_>,
    segments: &[Segment],
    ((a, ca), (b, cb)): ((u32, u32), (u32, u32)),
    at: impl Fn((i64, i64)) -> bool,
    theta: f64,
    exclude: usize,
) -> Option<Contact> {
    let (a, b) = (a as usize, b as usize);
    let (sa, sb) = (&segments[a], &segments[b]);
    let (ra, rb) = (sa.bounds, sb.bounds);
    if ra[0] > rb[2] || rb[0] > ra[2] || ra[1] > rb[3] || rb[1] > ra[3] {
        return None;
    }
    // Compared only in the cell of the overlap's lower-left corner: the cell of the
    // larger of two coordinates is the larger of their cells (rounding and floor are
    // monotone).
    if !at((sa.cells[0].max(sb.cells[0]), sa.cells[1].max(sb.cells[1]))) {
        return None;
    }
    let (ca, cb) = (ca as usize, cb as usize);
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
    let (ha, hb) = (sa.length, sb.length);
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

    /// Every pair of segments tested against the definition, without the grid.
    fn all_pairs(layout: &Layout<'_>, theta: f64, exclude: usize) -> Vec<(usize, usize, bool)> {
        let curve_of = |a: usize| {
            (0..layout.start.len())
                .rfind(|&c| layout.start[c] <= a)
                .unwrap()
        };
        let (x, y) = (layout.x, layout.y);
        let mut found = Vec::new();
        for a in 0..x.len() {
            for b in a + 1..x.len() {
                let (ca, cb) = (curve_of(a), curve_of(b));
                let d = (b - a).min(layout.len[ca] - (b - a));
                if ca == cb && d <= 1 {
                    continue;
                }
                let (a1, b1) = (layout.next(ca, a), layout.next(cb, b));
                let p = [(x[a], y[a]), (x[a1], y[a1])];
                let q = [(x[b], y[b]), (x[b1], y[b1])];
                let crossing = segments_cross(p, q);
                let gap = segment_distance(p, q);
                let h = 0.5
                    * (distance(x[a1] - x[a], y[a1] - y[a]) + distance(x[b1] - x[b], y[b1] - y[b]));
                let near = crossing || gap == 0.0 || gap < theta * h;
                if near && (ca != cb || d > exclude || crossing) {
                    found.push((a, b, crossing || gap == 0.0));
                }
            }
        }
        found
    }

    fn pairs(contacts: &[Contact]) -> Vec<(usize, usize, bool)> {
        let mut p: Vec<_> = contacts
            .iter()
            .map(|c| (c.a.min(c.b), c.a.max(c.b), c.crossing))
            .collect();
        p.sort_unstable();
        p
    }

    /// Three rough circles of radius about `scale`: two that overlap, a third `far` out in
    /// both directions (a small generator of its own).
    fn rough_circles(scale: f64, far: f64) -> Vec<(Vec<f64>, Vec<f64>)> {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..3)
            .map(|k| {
                let n = 150 + 40 * k;
                (0..n)
                    .map(|i| {
                        let t = std::f64::consts::TAU * i as f64 / n as f64;
                        let r = scale * (1.0 + 0.2 * (uniform() - 0.5));
                        let centre = if k == 2 { far } else { 1.9 * scale * k as f64 };
                        (
                            centre + r * t.cos(),
                            if k == 2 { far } else { 0.0 } + r * t.sin(),
                        )
                    })
                    .unzip()
            })
            .collect()
    }

    #[test]
    fn both_orders_find_every_pair_the_definition_gives_and_only_those() {
        let mut finder = ContactFinder::default();
        // The third curve near, and 10^10 radii out: the cells' range then exceeds one u64
        // and the cells compare as pairs.
        for (scale, far) in [(1.0, 5.0), (0.01, -0.03), (1e-6, 1e4)] {
            let curves = rough_circles(scale, far);
            let mut start = vec![0];
            let (mut x, mut y) = (Vec::new(), Vec::new());
            for (cx, cy) in &curves {
                x.extend_from_slice(cx);
                y.extend_from_slice(cy);
                start.push(x.len());
            }
            let len: Vec<usize> = curves.iter().map(|c| c.0.len()).collect();
            start.pop();
            let layout = Layout {
                x: &x,
                y: &y,
                start: &start,
                len: &len,
            };
            for (theta, exclude) in [(0.0, 1), (0.5, 2), (1.5, 2), (1.5, 5)] {
                let expected = all_pairs(&layout, theta, exclude);
                assert!(expected.iter().any(|p| p.2));
                assert_eq!(expected.iter().any(|p| !p.2), theta > 0.0);
                let ordered = finder.find(&layout, theta, exclude).to_vec();
                assert_eq!(
                    pairs(&ordered),
                    expected,
                    "find, {scale} {far}, theta {theta}"
                );
                let any = finder.find_any_order(&layout, theta, exclude).to_vec();
                assert_eq!(
                    pairs(&any),
                    expected,
                    "find_any_order, {scale} {far}, theta {theta}"
                );
            }
        }
    }

    #[test]
    fn the_cell_of_a_coordinate_is_its_floor_saturated() {
        for v in [
            0.0,
            -0.0,
            0.5,
            -0.5,
            -1.0,
            1.0,
            -2.5,
            1e15 + 0.5,
            -1e15 - 0.5,
            9.3e18,
            -9.3e18,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -9_223_372_036_854_775_808.0,
        ] {
            assert_eq!(floor_to_i64(v), v.floor() as i64, "{v}");
        }
    }
}
