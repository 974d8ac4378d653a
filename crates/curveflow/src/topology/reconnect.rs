//! Reconnecting the boundary at its contacts, and what is left to keep.
//!
//! The boundary is one permutation `next` of all nodes, one cycle per curve. At a contact
//! of segments `a → next(a)` and `b → next(b)` the two successors are swapped: two cycles
//! become one (a merge), one becomes two (a split), and two crossing segments become two
//! that do not cross, with every curve still running with its region on its left. Swaps
//! at distinct nodes commute, so the result does not depend on the order of the contacts;
//! a contact zone of many facing pairs leaves, between consecutive swaps, slivers of a few
//! nodes that the clean-up removes.
//!
//! What the swaps leave is then judged by the geometry: a counter-clockwise loop must lie
//! where the rest of the region has winding number 0 (else it is the doubly covered overlap
//! of two merging fronts, the lens of two overlapping discs), a clockwise one where it has
//! winding number 1 (a hole; else it is the inverted tail of a front that overtook
//! itself); loops of fewer than [`MIN_LOOP_NODES`] nodes at the spacing of the curves they
//! came from, or of area below the square of that spacing, are slivers.
//!
//! Under [`TopologyMode::KeepApart`] only a curve's contacts with itself reconnect, and the
//! other curves are distinct objects: a loop that is not a sliver must sit where the other
//! curves have the winding number its parent had beside them (0 for an outer curve, 1 for
//! a hole). Elsewhere it went into another curve within the step, and judging it by the
//! geometry would drop a distinct curve as overlap: that is [`Entered`], for the caller to
//! stop the run with.

use super::contacts::{Contact, Layout};
use super::resample::resample;
use super::TopologyMode;
use crate::geometry;

/// Fewest nodes a loop left by a reconnection keeps, resampled at its parents' spacing.
pub const MIN_LOOP_NODES: usize = 6;

/// A closed curve the reconnection made.
#[derive(Debug, Clone, PartialEq)]
pub struct Loop {
    /// Its nodes, resampled at its parents' spacing, in the region's orientation.
    pub x: Vec<f64>,
    /// Its nodes.
    pub y: Vec<f64>,
    /// Curves of the layout whose nodes it joins.
    pub parents: Vec<usize>,
}

impl Loop {
    /// Whether it bounds a hole (runs clockwise).
    pub fn is_hole(&self) -> bool {
        geometry::polygon_area(&self.x, &self.y) < 0.0
    }
}

/// The outcome of a reconnection: which curves it replaced and by what.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Reconnection {
    /// For every curve of the layout, whether it was replaced.
    pub replaced: Vec<bool>,
    /// The loops that replace them.
    pub loops: Vec<Loop>,
}

/// Where a loop of a curve kept apart lies inside (or, a hole's, outside) another curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entered {
    /// The loop's first node.
    pub x: f64,
    /// Its y.
    pub y: f64,
}

/// Winding number of the closed polygon `(x, y)` around `p` (Sunday's crossing rule).
pub fn winding_number(x: &[f64], y: &[f64], p: (f64, f64)) -> i64 {
    let n = x.len();
    let mut w = 0;
    let mut j = n - 1;
    for i in 0..n {
        let (ax, ay, bx, by) = (x[j], y[j], x[i], y[i]);
        let side = (bx - ax) * (p.1 - ay) - (p.0 - ax) * (by - ay);
        if ay <= p.1 {
            if by > p.1 && side > 0.0 {
                w += 1;
            }
        } else if by <= p.1 && side < 0.0 {
            w -= 1;
        }
        j = i;
    }
    w
}

/// Swaps successors at the contacts `mode` takes (every one under [`TopologyMode::On`], a
/// curve's with itself under [`TopologyMode::KeepApart`]; crossings first, then the
/// closest); `Ok(None)` where none is taken. `spacing[c]` is the mean segment length of
/// curve `c`.
pub fn reconnect(
    layout: &Layout<'_>,
    contacts: &[Contact],
    spacing: &[f64],
    mode: TopologyMode,
) -> Result<Option<Reconnection>, Entered> {
    let keep_apart = mode == TopologyMode::KeepApart;
    let accept = |k: &Contact| !keep_apart || k.curves.0 == k.curves.1;
    let (x, y) = (layout.x, layout.y);
    let curves = layout.start.len();
    let mut curve_of = vec![0; x.len()];
    let mut next = vec![0; x.len()];
    for c in 0..curves {
        for a in layout.start[c]..layout.start[c] + layout.len[c] {
            curve_of[a] = c;
            next[a] = layout.next(c, a);
        }
    }
    let facing = |k: &Contact| {
        let (a1, b1) = (next[k.a], next[k.b]);
        let dot = (x[a1] - x[k.a]) * (x[b1] - x[k.b]) + (y[a1] - y[k.a]) * (y[b1] - y[k.b]);
        k.crossing || dot < 0.0
    };
    let mut order: Vec<&Contact> = contacts.iter().filter(|k| accept(k) && facing(k)).collect();
    order.sort_by(|p, q| {
        (!p.crossing, p.distance)
            .partial_cmp(&(!q.crossing, q.distance))
            .unwrap()
    });
    let mut used = vec![false; x.len()];
    let mut replaced = vec![false; curves];
    for k in order {
        if used[k.a] || used[k.b] {
            continue;
        }
        used[k.a] = true;
        used[k.b] = true;
        next.swap(k.a, k.b);
        replaced[k.curves.0] = true;
        replaced[k.curves.1] = true;
    }
    if !replaced.contains(&true) {
        return Ok(None);
    }
    let mut visited = vec![false; x.len()];
    let mut raw: Vec<(Vec<usize>, f64)> = Vec::new();
    for c in (0..curves).filter(|&c| replaced[c]) {
        for s in layout.start[c]..layout.start[c] + layout.len[c] {
            if visited[s] {
                continue;
            }
            let mut cycle = Vec::new();
            let mut a = s;
            while !visited[a] {
                visited[a] = true;
                cycle.push(a);
                a = next[a];
            }
            let cx: Vec<f64> = cycle.iter().map(|&i| x[i]).collect();
            let cy: Vec<f64> = cycle.iter().map(|&i| y[i]).collect();
            let area = if cycle.len() >= 3 {
                geometry::polygon_area(&cx, &cy)
            } else {
                0.0
            };
            raw.push((cycle, area));
        }
    }
    // The largest first, so that each is judged against the loops kept before it.
    raw.sort_by(|p, q| q.1.abs().partial_cmp(&p.1.abs()).unwrap());
    let mut loops: Vec<Loop> = Vec::new();
    for (cycle, area) in raw {
        let mut parents: Vec<usize> = cycle.iter().map(|&i| curve_of[i]).collect();
        parents.sort_unstable();
        parents.dedup();
        let h = parents.iter().map(|&c| spacing[c]).sum::<f64>() / parents.len() as f64;
        if cycle.len() < 3 || area.abs() < h * h {
            continue;
        }
        let cx: Vec<f64> = cycle.iter().map(|&i| x[i]).collect();
        let cy: Vec<f64> = cycle.iter().map(|&i| y[i]).collect();
        let nodes = (geometry::length(&cx, &cy) / h).round() as usize;
        if nodes < MIN_LOOP_NODES {
            continue;
        }
        let p = (cx[0], cy[0]);
        if let (true, &[parent]) = (keep_apart, &parents[..]) {
            // Its one parent (a curve reconnected only with itself) against every other
            // curve as the step left it: the loops the others' own reconnections make of
            // them wind round p as they did, but in the thin quadrilaterals of their swaps.
            let winding_of = |c: usize| {
                let r = layout.start[c]..layout.start[c] + layout.len[c];
                winding_number(&x[r.clone()], &y[r], p)
            };
            let beside: i64 = (0..curves).filter(|&c| c != parent).map(winding_of).sum();
            let r = layout.start[parent]..layout.start[parent] + layout.len[parent];
            let was_hole = geometry::polygon_area(&x[r.clone()], &y[r]) < 0.0;
            if beside != i64::from(was_hole) {
                return Err(Entered { x: p.0, y: p.1 });
            }
        }
        let mut others: i64 = (0..curves)
            .filter(|&c| !replaced[c])
            .map(|c| {
                let r = layout.start[c]..layout.start[c] + layout.len[c];
                winding_number(&x[r.clone()], &y[r], p)
            })
            .sum();
        others += loops
            .iter()
            .map(|l| winding_number(&l.x, &l.y, p))
            .sum::<i64>();
        let wanted = if area > 0.0 { 0 } else { 1 };
        if others != wanted {
            continue;
        }
        let (rx, ry) = resample(&cx, &cy, nodes);
        loops.push(Loop {
            x: rx,
            y: ry,
            parents,
        });
    }
    Ok(Some(Reconnection { replaced, loops }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::topology::contacts::ContactFinder;

    /// Two discs of radius 1 whose centres are `distance` apart, `n` nodes each.
    fn two_discs(distance: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        let c = shapes::circle(n, 1.0);
        let mut x: Vec<f64> = c.x().iter().map(|v| v - distance / 2.0).collect();
        let mut y = c.y().to_vec();
        x.extend(c.x().iter().map(|v| v + distance / 2.0));
        y.extend_from_slice(c.y());
        (x, y)
    }

    #[test]
    fn overlapping_discs_leave_their_union_and_lose_the_lens() {
        let n = 400;
        let (x, y) = two_discs(1.5, n);
        let layout = Layout {
            x: &x,
            y: &y,
            start: &[0, n],
            len: &[n, n],
        };
        let contacts = ContactFinder::default().find(&layout, 0.0, 2).to_vec();
        let h = 2.0 * std::f64::consts::PI / n as f64;
        let result = reconnect(&layout, &contacts, &[h, h], TopologyMode::On)
            .unwrap()
            .unwrap();
        assert_eq!(result.replaced, [true, true]);
        let [union] = result.loops.as_slice() else {
            panic!("{} loops", result.loops.len());
        };
        assert_eq!(union.parents, [0, 1]);
        assert!(!union.is_hole());
        // The union of two unit discs 1.5 apart: 2π − (lens area), the lens 2 acos(0.75) − 0.75·√(1 − 0.75²)·2.
        let lens = 2.0 * (0.75_f64.acos() - 0.75 * (1.0 - 0.75 * 0.75_f64).sqrt());
        let exact = 2.0 * std::f64::consts::PI - lens;
        let area = geometry::polygon_area(&union.x, &union.y);
        // Measured 0.37 h² short: the inscribed polygons' deficit and the chords cut at the
        // two crossings and resampled.
        assert!((area - exact).abs() < h * h, "{area} {exact}");
        // Resampled at the parents' spacing.
        let length = geometry::length(&union.x, &union.y);
        assert!((length / union.x.len() as f64 - h).abs() < 0.01 * h);
    }

    /// Two squares of side 0.6 joined by a neck whose sides cross twice (at x = ±0.1), both
    /// squares counter-clockwise, the diamond between the crossings clockwise; `h` apart
    /// nodes, followed by a disc of radius `radius` round `(centre, 0)`.
    fn hourglass_and_disc(h: f64, centre: f64, radius: f64) -> (Vec<f64>, Vec<f64>, usize) {
        let corners = [
            (-0.2, -0.05),
            (0.0, 0.05),
            (0.2, -0.05),
            (0.2, -0.3),
            (0.8, -0.3),
            (0.8, 0.3),
            (0.2, 0.3),
            (0.2, 0.05),
            (0.0, -0.05),
            (-0.2, 0.05),
            (-0.2, 0.3),
            (-0.8, 0.3),
            (-0.8, -0.3),
            (-0.2, -0.3),
        ];
        let (cx, cy): (Vec<f64>, Vec<f64>) = corners.iter().copied().unzip();
        let n = (geometry::length(&cx, &cy) / h).round() as usize;
        let (mut x, mut y) = resample(&cx, &cy, n);
        let disc = shapes::circle(
            (std::f64::consts::TAU * radius / h).round() as usize,
            radius,
        );
        x.extend(disc.x().iter().map(|v| v + centre));
        y.extend_from_slice(disc.y());
        (x, y, n)
    }

    #[test]
    fn under_keep_apart_a_curve_splits_but_a_loop_inside_another_curve_is_refused() {
        let h = 0.01;
        let spacing = [h, h];
        // The disc far off: the hourglass splits at its crossings into its two squares and
        // drops the inverted diamond between them.
        let (x, y, n) = hourglass_and_disc(h, 3.0, 0.45);
        let len = [n, x.len() - n];
        let layout = Layout {
            x: &x,
            y: &y,
            start: &[0, n],
            len: &len,
        };
        let contacts = ContactFinder::default().find(&layout, 0.0, 2).to_vec();
        let split = reconnect(&layout, &contacts, &spacing, TopologyMode::KeepApart);
        let split = split.unwrap().unwrap();
        assert_eq!(split.replaced, [true, false]);
        let mut areas: Vec<f64> = split
            .loops
            .iter()
            .map(|l| geometry::polygon_area(&l.x, &l.y))
            .collect();
        areas.sort_by(f64::total_cmp);
        // Each square with its half of the neck outside the diamond: 0.36 + 0.1·0.1/2.
        assert_eq!(areas.len(), 2);
        for area in areas {
            assert!((area - 0.365).abs() < 2.0 * h, "{area}");
        }
        // The disc round the right square (radius 0.45 round (0.5, 0)): that square went into
        // another curve, which keep apart may neither join nor drop it for.
        let (x, y, n) = hourglass_and_disc(h, 0.5, 0.45);
        let layout = Layout {
            x: &x,
            y: &y,
            start: &[0, n],
            len: &[n, x.len() - n],
        };
        let contacts = ContactFinder::default().find(&layout, 0.0, 2).to_vec();
        let entered = reconnect(&layout, &contacts, &spacing, TopologyMode::KeepApart);
        let Err(Entered { x: px, y: py }) = entered else {
            panic!("{entered:?}");
        };
        assert_eq!(winding_number(&x[n..], &y[n..], (px, py)), 1);
        // With topology on, the same crossings merge the two curves.
        let merged = reconnect(&layout, &contacts, &spacing, TopologyMode::On);
        let merged = merged.unwrap().unwrap();
        assert_eq!(merged.replaced, [true, true]);
        assert!(merged.loops.iter().any(|l| l.parents == [0, 1]));
    }

    #[test]
    fn a_contact_refused_leaves_the_curves_as_they_are() {
        let n = 200;
        let (x, y) = two_discs(1.5, n);
        let layout = Layout {
            x: &x,
            y: &y,
            start: &[0, n],
            len: &[n, n],
        };
        let contacts = ContactFinder::default().find(&layout, 0.0, 2).to_vec();
        let kept = reconnect(&layout, &contacts, &[0.03, 0.03], TopologyMode::KeepApart);
        assert_eq!(kept, Ok(None));
    }

    #[test]
    fn the_winding_number_counts_turns_with_their_sign() {
        let c = shapes::circle(50, 1.0);
        assert_eq!(winding_number(c.x(), c.y(), (0.1, 0.2)), 1);
        assert_eq!(winding_number(c.x(), c.y(), (1.5, 0.0)), 0);
        let r = c.reversed();
        assert_eq!(winding_number(r.x(), r.y(), (0.0, 0.0)), -1);
    }
}
