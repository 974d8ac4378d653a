//! Topological changes of a region's boundary between steps: contacts found in expected
//! O(n) ([`contacts`]), reconnected ([`reconnect`]), the new curves resampled
//! ([`resample`]). [`crate::RegionStepper`] calls them after every accepted step.

pub mod contacts;
pub mod reconnect;
pub mod resample;

use crate::error::{Error, Result};

/// What happens where parts of the boundary meet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TopologyMode {
    /// Nothing: curves pass through each other and themselves, as one curve always did.
    Off,
    /// A curve that touches itself splits, two curves that touch merge.
    On,
    /// A curve that touches itself splits, but distinct curves never merge: the nodes where
    /// they meet stop there (touching objects of an image stay two objects).
    KeepApart,
}

impl TopologyMode {
    /// The name used in the Python API.
    pub fn name(self) -> &'static str {
        match self {
            Self::Off => "off",
            Self::On => "on",
            Self::KeepApart => "keep apart",
        }
    }

    /// Parses a name; the error lists the valid ones.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "off" => Ok(Self::Off),
            "on" => Ok(Self::On),
            "keep apart" => Ok(Self::KeepApart),
            _ => Err(Error::Unsupported(format!(
                "unknown topology \"{name}\": choose \"on\", \"off\" or \"keep apart\""
            ))),
        }
    }
}

/// How contacts are found and treated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopologyOptions {
    /// What a contact does.
    pub mode: TopologyMode,
    /// Two segments of lengths h1, h2 are in contact below a distance `contact · (h1 + h2) / 2`.
    pub contact: f64,
}

impl TopologyOptions {
    /// Default contact distance, in node spacings: half a segment, small enough that two
    /// parts of a resolved curve (a neck, a mouth, of a few segments' width) never count
    /// as touching, and large enough that fronts approaching at a few hundredths of a
    /// segment per step (the schemes' usual Δt) are caught before they cross, so that a
    /// crossing, which is also a contact, is the exception.
    pub const DEFAULT_CONTACT: f64 = 0.5;

    /// Options with the default contact distance.
    pub fn new(mode: TopologyMode) -> Self {
        Self {
            mode,
            contact: Self::DEFAULT_CONTACT,
        }
    }

    /// Refuses a contact distance outside (0, 1]: beyond a whole segment, two consecutive
    /// segments of a curve that turns sharply already count as touching.
    pub fn validate(&self) -> Result<()> {
        if !(self.contact > 0.0 && self.contact <= 1.0) {
            return Err(Error::InvalidParameter {
                name: "contact",
                value: self.contact,
                allowed: "the contact distance is a fraction of the node spacing in (0, 1]",
            });
        }
        Ok(())
    }
}

/// What happened to the region's curves at a topological change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// One curve became several.
    Split,
    /// Several curves became one (or more).
    Merge,
    /// A curve disappeared: it shrank to nothing, or all of it was overlap.
    Vanished,
    /// A curve closed around a part of the outside, which is now a hole.
    HoleCreated,
}

impl EventKind {
    const ALL: [Self; 4] = [Self::Split, Self::Merge, Self::Vanished, Self::HoleCreated];

    /// Its number in a checkpoint.
    pub(crate) fn code(self) -> f64 {
        Self::ALL.iter().position(|&k| k == self).unwrap_or(0) as f64
    }

    /// The kind of a checkpoint's number.
    pub(crate) fn from_code(code: f64) -> Result<Self> {
        Self::ALL
            .get(code as usize)
            .copied()
            .filter(|_| code.fract() == 0.0 && code >= 0.0)
            .ok_or_else(|| {
                Error::Unsupported(format!(
                    "the region's checkpoint has an event of kind {code}"
                ))
            })
    }

    /// The name used in the Python API.
    pub fn name(self) -> &'static str {
        match self {
            Self::Split => "split",
            Self::Merge => "merge",
            Self::Vanished => "vanished",
            Self::HoleCreated => "hole created",
        }
    }
}

/// One entry of a region run's event log.
#[derive(Debug, Clone, PartialEq)]
pub struct TopologyEvent {
    /// Time at the end of the step after which it happened.
    pub time: f64,
    /// What happened.
    pub kind: EventKind,
    /// Ids of the curves before.
    pub parents: Vec<u64>,
    /// Ids of the curves after (empty for [`EventKind::Vanished`]).
    pub children: Vec<u64>,
}

/// Where two segments of a region's curves cross: `(curve, segment, other curve, other
/// segment, x, y)`, segments named by their first node.
pub type Crossing = (usize, usize, usize, usize, f64, f64);

/// The first place where the curves cross or touch each other or themselves (two segments
/// that are not neighbours along one curve): `(curve, segment, other curve, other segment,
/// x, y)`, segments named by their first node; `None` for a region of disjoint simple curves.
///
/// Which crossing is first follows [`contacts::ContactFinder::find`]'s order; the faster
/// search in any order, which finds the same pairs, answers the common case, a region
/// without any.
pub fn first_crossing(
    curves: &[(&[f64], &[f64])],
) -> Option<(usize, usize, usize, usize, f64, f64)> {
    let mut x = Vec::new();
    let mut y = Vec::new();
    let (mut start, mut len) = (Vec::new(), Vec::new());
    for (cx, cy) in curves {
        start.push(x.len());
        len.push(cx.len());
        x.extend_from_slice(cx);
        y.extend_from_slice(cy);
    }
    let layout = contacts::Layout {
        x: &x,
        y: &y,
        start: &start,
        len: &len,
    };
    let mut finder = contacts::ContactFinder::default();
    if finder.find_any_order(&layout, 0.0, 1).is_empty() {
        return None;
    }
    let found = finder.find(&layout, 0.0, 1);
    let first = found.iter().min_by_key(|c| (c.curves, c.a.min(c.b)))?;
    let (ca, cb) = first.curves;
    let (a1, b1) = (layout.next(ca, first.a), layout.next(cb, first.b));
    // Where the two lines meet (their first segment's midpoint for parallel ones).
    let (px, py) = (x[a1] - x[first.a], y[a1] - y[first.a]);
    let (qx, qy) = (x[b1] - x[first.b], y[b1] - y[first.b]);
    let cross = px * qy - py * qx;
    let s = if cross == 0.0 {
        0.5
    } else {
        (((x[first.b] - x[first.a]) * qy - (y[first.b] - y[first.a]) * qx) / cross).clamp(0.0, 1.0)
    };
    let (a, b) = (first.a - start[ca], first.b - start[cb]);
    Some((ca, a, cb, b, x[first.a] + s * px, y[first.a] + s * py))
}

/// How many of the other curves wind around each curve's first node (a nonzero winding
/// number): the nesting depth that tells a region's holes from its outer curves, in one
/// call for all curves of a region.
///
/// A point below a curve's lowest node, or at or above its highest, is passed by none of its
/// edges in [`reconnect::winding_number`]'s crossing rule, whose comparisons alone then give
/// 0: such pairs are not read (most of them, for objects side by side).
pub fn nesting_depths(curves: &[(&[f64], &[f64])]) -> Vec<usize> {
    let mut depths = vec![0; curves.len()];
    for (j, (x, y)) in curves.iter().enumerate() {
        let (low, high) = y
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                (l.min(v), h.max(v))
            });
        for (i, (px, py)) in curves.iter().enumerate() {
            let p = (px[0], py[0]);
            if i != j && p.1 >= low && p.1 < high && reconnect::winding_number(x, y, p) != 0 {
                depths[i] += 1;
            }
        }
    }
    depths
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn nesting_depths_count_the_curves_around_each_first_node() {
        // Rings of radii 3, 2 and 1 about the origin (the inner two clockwise, as holes and
        // islands run the other way: a winding number of −1 counts too), and a circle beside
        // them.
        let ring = |r: f64, clockwise: bool| {
            let c = shapes::circle(64, r);
            let c = if clockwise { c.reversed() } else { c };
            (c.x().to_vec(), c.y().to_vec())
        };
        let (a, b, c) = (ring(3.0, false), ring(2.0, true), ring(1.0, false));
        let (dx, dy) = shifted(&shapes::circle(32, 0.5), 5.0);
        let curves = [
            (&a.0[..], &a.1[..]),
            (&b.0[..], &b.1[..]),
            (&c.0[..], &c.1[..]),
            (&dx[..], &dy[..]),
        ];
        assert_eq!(nesting_depths(&curves), [0, 1, 2, 0]);
        assert!(nesting_depths(&[]).is_empty());
        // Points on a curve's lowest and highest level (the squares share their rows), and
        // rotated stars of every size about nearby centres: the counts of every pair read.
        let square =
            |x0: f64, y0: f64, s: f64| (vec![x0, x0 + s, x0 + s, x0], vec![y0, y0, y0 + s, y0 + s]);
        let (p, q, r) = (
            square(0.0, 0.0, 4.0),
            square(1.0, 0.0, 1.0),
            square(1.0, 3.0, 1.0),
        );
        let mut state = 7_u64;
        let mut stars: Vec<(Vec<f64>, Vec<f64>)> = vec![p, q, r];
        for k in 0..12 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let (cx, cy) = (
                (state >> 40) as f64 / 2e7,
                (state >> 20 & 0xfffff) as f64 / 2e5,
            );
            let n = 5 + k;
            stars.push(
                (0..2 * n)
                    .map(|i| {
                        let t = std::f64::consts::PI * i as f64 / n as f64 + k as f64;
                        let r = (1.0 + k as f64 / 3.0) * if i % 2 == 0 { 1.0 } else { 0.4 };
                        (cx + r * t.cos(), cy + r * t.sin())
                    })
                    .unzip(),
            );
        }
        let curves: Vec<(&[f64], &[f64])> = stars.iter().map(|(x, y)| (&x[..], &y[..])).collect();
        let every: Vec<usize> = (0..curves.len())
            .map(|i| {
                let p = (curves[i].0[0], curves[i].1[0]);
                (0..curves.len())
                    .filter(|&j| {
                        j != i && reconnect::winding_number(curves[j].0, curves[j].1, p) != 0
                    })
                    .count()
            })
            .collect();
        assert_eq!(nesting_depths(&curves), every);
        assert!(every.iter().filter(|&&d| d > 0).count() >= 4, "{every:?}");
    }

    fn shifted(curve: &crate::Curve, dx: f64) -> (Vec<f64>, Vec<f64>) {
        (
            curve.x().iter().map(|x| x + dx).collect(),
            curve.y().to_vec(),
        )
    }

    #[test]
    fn disjoint_curves_have_no_first_crossing_and_crossing_ones_name_the_place() {
        let circle = shapes::circle(200, 1.0);
        let (ax, ay) = shifted(&circle, -1.05);
        let (bx, by) = shifted(&circle, 1.05);
        assert_eq!(first_crossing(&[(&ax, &ay), (&bx, &by)]), None);
        // Unit circles 1 apart cross at (0, ±√3/2); the first crossing is of curves 0 and 1,
        // on both polygons' chords (within their sagitta, 1 − cos(π/200) < 1.3e-4).
        let (ax, ay) = shifted(&circle, -0.5);
        let (bx, by) = shifted(&circle, 0.5);
        let (ca, a, cb, b, x, y) = first_crossing(&[(&ax, &ay), (&bx, &by)]).unwrap();
        assert_eq!((ca, cb), (0, 1));
        assert!(a < 200 && b < 200);
        assert!(
            x.abs() < 1e-3 && (y.abs() - 0.75_f64.sqrt()).abs() < 1e-3,
            "{x} {y}"
        );
        // A figure-eight crosses itself once, at the origin.
        let eight = shapes::figure_eight(101, 1.35);
        let (c, _, d, _, x, y) = first_crossing(&[(eight.x(), eight.y())]).unwrap();
        assert_eq!((c, d), (0, 0));
        assert!(x.hypot(y) < 0.05, "{x} {y}");
    }
}
