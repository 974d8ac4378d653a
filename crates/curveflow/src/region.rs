//! A region: disjoint oriented closed curves (outer ones counter-clockwise, holes
//! clockwise) stepped together, with topological changes between steps.
//!
//! Each curve has its own stepper of one curve, which always sees it counter-clockwise: a
//! hole is handed over reversed, and the maker gives it the driving force of the other
//! side (−f for a scalar force), so that the region's outer normal and every scheme's
//! convention agree. The curves are independent within a step (each solves its own cyclic
//! systems), so they are stepped on several threads when the region is large enough for
//! that to pay. A step of the region succeeds only if every curve's step does; otherwise
//! every curve is put back. Then the contacts of the boundary are reconnected
//! ([`crate::topology`]) and the curves it made get fresh steppers.
//!
//! A region of one outer curve is the stepper of that curve and nothing more: its nodes,
//! checkpoint and numbers are that stepper's, bit for bit, until a contact changes it.

use crate::checkpoint::Checkpoint;
use crate::curve::Curve;
use crate::error::{Cause, Error, Result};
use crate::evolve::{StepControl, StepReport, Stepper};
use crate::topology::contacts::{self, ContactFinder, Layout};
use crate::topology::reconnect::{self, Loop};
use crate::topology::{EventKind, TopologyEvent, TopologyMode, TopologyOptions};

/// One curve of a region's state, in the order of the region's nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CurvePart {
    /// Stable identity: kept through the run, new for each curve a change makes.
    pub id: u64,
    /// Its nodes.
    pub nodes: usize,
    /// Whether it bounds a hole (runs clockwise).
    pub hole: bool,
}

/// The node ranges of a region's curves, which follow one another in its arrays.
pub fn node_ranges(parts: &[CurvePart]) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
    parts.iter().scan(0, |start, part| {
        let range = *start..*start + part.nodes;
        *start = range.end;
        Some(range)
    })
}

/// Where a curve came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Lineage {
    /// The curve.
    pub id: u64,
    /// The curves it was made of (none for an initial one).
    pub parents: Vec<u64>,
    /// Time it first existed.
    pub born: f64,
}

/// Makes the stepper of one curve, given counter-clockwise, and whether it bounds a hole.
pub type MakeStepper<S> = Box<dyn FnMut(&Curve, bool) -> Result<S> + Send>;

/// Is shown the whole region before every step: `(time, x, y, curves)`, the nodes curve
/// after curve in the region's orientation (outer curves counter-clockwise, holes
/// clockwise, so signed areas and Green's-theorem integrals over all of them subtract the
/// holes). A force that depends on the region as a whole, not on the curve it is evaluated
/// on (the Chan–Vese means of an image inside and outside every curve), reads it here once
/// a step, and every curve's force then uses it: each curve's stepper sees only its own
/// nodes. An error stops the step, as a force's does.
pub type BeforeStep =
    Box<dyn FnMut(f64, &[f64], &[f64], &[CurvePart]) -> std::result::Result<(), Cause> + Send>;

struct Part<S> {
    id: u64,
    hole: bool,
    stepper: S,
    /// Made since the [`BeforeStep`] hook last saw the region: its stepper evaluated the
    /// flow when it was built, before the hook saw the curve, and evaluates it again.
    fresh: bool,
    /// The state before the region's step, taken when a failure elsewhere may have to put it
    /// back; its buffers are reused from step to step, so taking it allocates nothing.
    before: Checkpoint,
    /// What its step of the region's step gave (a vanishing curve takes none).
    outcome: std::result::Result<StepReport, Cause>,
    /// Its nodes when the last full contact search saw them, and after its step how far
    /// (squared) its farthest node has moved from there and whether it has a fold: its
    /// share of the watch, measured on its own thread.
    seen_x: Vec<f64>,
    seen_y: Vec<f64>,
    moved2: f64,
    folded: bool,
}

impl<S: Stepper> Part<S> {
    fn new(id: u64, hole: bool, stepper: S) -> Self {
        Self {
            id,
            hole,
            stepper,
            fresh: true,
            before: Checkpoint::default(),
            outcome: Ok(StepReport::default()),
            seen_x: Vec::new(),
            seen_y: Vec::new(),
            moved2: 0.0,
            folded: false,
        }
    }

    /// Its share of the watch after a step: how far its nodes have moved since the last
    /// search saw them (infinitely far if it did not see this curve), and whether it folds.
    fn watch(&mut self) {
        let (x, y) = (self.stepper.x(), self.stepper.y());
        self.folded = contacts::has_fold(x, y);
        self.moved2 = if self.seen_x.len() == x.len() {
            let (sx, sy) = (&self.seen_x, &self.seen_y);
            (0..x.len()).fold(0.0, |m: f64, i| {
                m.max((x[i] - sx[i]).powi(2) + (y[i] - sy[i]).powi(2))
            })
        } else {
            f64::INFINITY
        };
    }

    /// Writes its nodes and system lengths, in the region's orientation, into its place in
    /// the region's arrays.
    fn show(&self, x: &mut [f64], y: &mut [f64], h: &mut [f64]) {
        let (sx, sy, sh) = (
            self.stepper.x(),
            self.stepper.y(),
            self.stepper.system_lengths(),
        );
        if self.hole {
            let n = sx.len();
            for i in 0..n {
                x[i] = sx[flipped(i, n)];
                y[i] = sy[flipped(i, n)];
                // Segment i of the hole joins its nodes i-1 and i: the stepper's segment
                // i+1 read backwards.
                h[i] = sh[flipped(i + n - 1, n)];
            }
        } else {
            x.copy_from_slice(sx);
            y.copy_from_slice(sy);
            h.copy_from_slice(sh);
        }
    }
}

/// The region's arrays of nodes and system lengths, or a part of them.
type Views<'a> = (&'a mut [f64], &'a mut [f64], &'a mut [f64]);

/// Splits off the first `n` values of each array.
fn split_views(views: Views<'_>, n: usize) -> (Views<'_>, Views<'_>) {
    let (x, rest_x) = views.0.split_at_mut(n);
    let (y, rest_y) = views.1.split_at_mut(n);
    let (h, rest_h) = views.2.split_at_mut(n);
    ((x, y, h), (rest_x, rest_y, rest_h))
}

/// Fewest nodes of a region for which stepping its curves on several threads pays: a
/// thread costs tens of microseconds to start, a step of a thousand nodes about as much.
const PARALLEL_MIN_NODES: usize = 4000;

/// Segments of one curve this many places apart or fewer are neighbours, in contact only
/// where they cross (see [`ContactFinder::find`]).
const NEIGHBOURS: usize = 2;

/// Rounds of reconnection after a step: one resolves what the step brought; a crossing
/// the first round's choice of pairs left is taken by the next.
const MAX_ROUNDS: usize = 4;

/// A curve shorter than this many node spacings of a region's longest curve does not limit an
/// adaptive run's step (see [`RegionStepper::too_far`]).
const SMALL_CURVE_SPACINGS: f64 = 4.0;

/// The contact search looks this many spacings further than the contact distance, so that
/// the steps after it may skip it while no node has moved far enough to close that margin.
const WATCH_MARGIN: f64 = 1.0;

/// What the last full contact search established: how far any node may move from where it
/// saw them (each part keeps its nodes then) before two parts could come within the contact
/// distance. A search costs a few times a step; nodes move a small fraction of a segment per
/// step, so most steps skip it.
#[derive(Default)]
struct Watch {
    /// Ids and node counts of the curves it saw; any change asks for a search.
    parts: Vec<(u64, usize)>,
    slack: f64,
    /// Farthest any node had moved from it after the last step, and by how much that grew.
    moved: f64,
    increment: f64,
}

/// The stepper of a region: one stepper of one curve per curve.
pub struct RegionStepper<S> {
    parts: Vec<Part<S>>,
    make: MakeStepper<S>,
    topology: TopologyOptions,
    threads: usize,
    time: f64,
    next_id: u64,
    events: Vec<TopologyEvent>,
    lineage: Vec<Lineage>,
    layout: Vec<CurvePart>,
    /// The region's nodes and system lengths, curve after curve in the region's orientation
    /// (unused for a region of one outer curve, whose stepper's own are shown).
    x: Vec<f64>,
    y: Vec<f64>,
    h: Vec<f64>,
    /// The contact search's view of the nodes: which part each curve of it is.
    start: Vec<usize>,
    len: Vec<usize>,
    owner: Vec<usize>,
    finder: ContactFinder,
    watch: Watch,
    /// Which curves vanish within the step being taken.
    vanishing: Vec<bool>,
    /// Whether a region of one outer curve checkpoints in the region's form too.
    region_checkpoints: bool,
    /// Every curve's nodes before an adaptive run's step, in the steppers' orientation, and
    /// each curve's length.
    before_x: Vec<f64>,
    before_y: Vec<f64>,
    before_lengths: Vec<f64>,
    /// What is shown the region before each step.
    before_step: Option<BeforeStep>,
}

/// Node `i` of a curve of `n` nodes, read in the other direction (node 0 kept).
fn flipped(i: usize, n: usize) -> usize {
    (n - i) % n
}

fn push_oriented(into: &mut Vec<f64>, values: &[f64], hole: bool) {
    let n = values.len();
    if hole {
        into.extend((0..n).map(|i| values[flipped(i, n)]));
    } else {
        into.extend_from_slice(values);
    }
}

impl<S: Stepper + Send> RegionStepper<S> {
    /// A region of `curves` (each counter-clockwise for an outer boundary, clockwise for a
    /// hole, as the caller has checked), stepped by the steppers `make` builds, with
    /// `topology`, on up to `threads` threads.
    pub fn new(
        curves: &[Curve],
        mut make: MakeStepper<S>,
        topology: TopologyOptions,
        threads: usize,
    ) -> Result<Self> {
        topology.validate()?;
        if curves.is_empty() {
            return Err(Error::Unsupported(
                "a region needs at least one curve: give one or more closed curves".to_owned(),
            ));
        }
        let mut parts = Vec::with_capacity(curves.len());
        for (id, curve) in curves.iter().enumerate() {
            let hole = !curve.is_counter_clockwise();
            let stepper = if hole {
                make(&curve.reversed(), true)?
            } else {
                make(curve, false)?
            };
            parts.push(Part::new(id as u64, hole, stepper));
        }
        let lineage = (0..curves.len() as u64)
            .map(|id| Lineage {
                id,
                parents: Vec::new(),
                born: 0.0,
            })
            .collect();
        let mut region = Self {
            parts,
            make,
            topology,
            threads: threads.max(1),
            time: 0.0,
            next_id: curves.len() as u64,
            events: Vec::new(),
            lineage,
            layout: Vec::new(),
            x: Vec::new(),
            y: Vec::new(),
            h: Vec::new(),
            start: Vec::new(),
            len: Vec::new(),
            owner: Vec::new(),
            finder: ContactFinder::default(),
            watch: Watch::default(),
            vanishing: Vec::new(),
            region_checkpoints: false,
            before_x: Vec::new(),
            before_y: Vec::new(),
            before_lengths: Vec::new(),
            before_step: None,
        };
        region.refresh();
        Ok(region)
    }

    /// The region with `hook` shown the region before every step ([`BeforeStep`]).
    pub fn with_before_step(self, hook: BeforeStep) -> Self {
        Self {
            before_step: Some(hook),
            ..self
        }
    }

    /// Shows the region to the [`BeforeStep`] hook, then has every curve made since it last
    /// saw the region evaluate its flow again. Without a hook nothing happens, so a run
    /// without one is what it always was. The region's nodes and layout are those of the
    /// last [`Self::refresh`], which every change of the curves ends with.
    fn show_region(&mut self) -> std::result::Result<(), Cause> {
        let Some(hook) = self.before_step.as_mut() else {
            return Ok(());
        };
        let (x, y) = match self.parts.as_slice() {
            [part] if !part.hole => (part.stepper.x(), part.stepper.y()),
            _ => (&self.x[..], &self.y[..]),
        };
        hook(self.time, x, y, &self.layout)?;
        for p in self.parts.iter_mut().filter(|p| p.fresh) {
            p.stepper.renew_frame()?;
            p.fresh = false;
        }
        Ok(())
    }

    /// Makes [`Stepper::checkpoint`] the region's form even while the region is one outer
    /// curve: a region run's checkpoint then keeps the curves' identities and the history,
    /// for a region run to continue (a run of one curve keeps its stepper's own).
    pub fn with_region_checkpoints(mut self) -> Self {
        self.region_checkpoints = true;
        self
    }

    /// Sets the time of the current state (a continued run's), which events are dated from.
    pub fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    /// The event log so far.
    pub fn events(&self) -> &[TopologyEvent] {
        &self.events
    }

    /// Where every curve of the run came from, in the order they appeared.
    pub fn lineage(&self) -> &[Lineage] {
        &self.lineage
    }

    /// Gives a solution of this region's run its event log and lineage.
    pub fn finish(&self, solution: &mut crate::Solution) {
        solution.events = self.events.clone();
        solution.lineage = self.lineage.clone();
    }

    /// The stepper of the only curve, for a region of one outer curve.
    pub fn single(&self) -> Option<&S> {
        match self.parts.as_slice() {
            [part] if !part.hole => Some(&part.stepper),
            _ => None,
        }
    }

    /// Every curve's checkpoint under `<k>:` with its id and side, and the region's time,
    /// next id, event log and lineage: a run continued from it goes on with the same
    /// identities and history.
    fn region_checkpoint(&self) -> Checkpoint {
        let inner = self
            .parts
            .first()
            .map_or_else(String::new, |p| p.stepper.checkpoint().kind);
        let mut checkpoint = Checkpoint::new(&format!("region:{inner}"))
            .number("curves", self.parts.len() as f64)
            .number("time", self.time)
            .number("next_id", self.next_id as f64);
        checkpoint = write_history(checkpoint, &self.events, &self.lineage);
        for (k, p) in self.parts.iter().enumerate() {
            let own = p.stepper.checkpoint();
            checkpoint = checkpoint
                .number(&format!("{k}:id"), p.id as f64)
                .number(&format!("{k}:hole"), f64::from(u8::from(p.hole)));
            for (name, values) in &own.arrays {
                checkpoint = checkpoint.array(&format!("{k}:{name}"), values);
            }
            for (name, value) in &own.numbers {
                checkpoint = checkpoint.number(&format!("{k}:{name}"), *value);
            }
        }
        checkpoint
    }

    /// Keeps every curve's nodes and length before an adaptive run's step; returns the node
    /// spacing of the longest curve, the region's resolution.
    fn record_before(&mut self) -> f64 {
        self.before_x.clear();
        self.before_y.clear();
        self.before_lengths.clear();
        let mut resolution = (0.0, 0.0);
        for p in &self.parts {
            let (x, y) = (p.stepper.x(), p.stepper.y());
            self.before_x.extend_from_slice(x);
            self.before_y.extend_from_slice(y);
            let length = crate::geometry::length(x, y);
            self.before_lengths.push(length);
            if length > resolution.0 {
                resolution = (length, length / x.len() as f64);
            }
        }
        resolution.1
    }

    /// [`Cause::ContactStepTooLong`] when a node of a curve not in `vanishing` moved further
    /// in the step than a quarter of the contact distance at the node spacing (the shortest
    /// of the curves' mean segment lengths before the step). Curves shorter than
    /// [`SMALL_CURVE_SPACINGS`] spacings of the longest curve (`resolution`) are left out:
    /// one about to vanish moves ever faster on ever shorter segments, and holding the
    /// region's step to it would take the step to nothing before the curve's collapse test
    /// drops it.
    fn too_far(&self, vanishing: &[bool], resolution: f64) -> Option<Cause> {
        let (mut moved, mut spacing) = (0.0_f64, f64::INFINITY);
        let mut start = 0;
        for ((p, &gone), &length) in self.parts.iter().zip(vanishing).zip(&self.before_lengths) {
            let (x, y) = (p.stepper.x(), p.stepper.y());
            let n = x.len();
            let (bx, by) = (
                &self.before_x[start..start + n],
                &self.before_y[start..start + n],
            );
            start += n;
            if gone || length < SMALL_CURVE_SPACINGS * resolution {
                continue;
            }
            spacing = spacing.min(length / n as f64);
            for i in 0..n {
                moved = moved.max((x[i] - bx[i]).hypot(y[i] - by[i]));
            }
        }
        let limit = 0.25 * self.topology.contact * spacing;
        (moved > limit).then_some(Cause::ContactStepTooLong { moved, limit })
    }

    /// The layout of the curves, and for a region of several the arrays it shows.
    fn refresh(&mut self) {
        self.layout.clear();
        self.layout.extend(self.parts.iter().map(|p| CurvePart {
            id: p.id,
            nodes: p.stepper.x().len(),
            hole: p.hole,
        }));
        if self.single().is_some() {
            return;
        }
        let total = self.layout.iter().map(|p| p.nodes).sum();
        for values in [&mut self.x, &mut self.y, &mut self.h] {
            values.resize(total, 0.0);
        }
        let mut views: Views<'_> = (&mut self.x, &mut self.y, &mut self.h);
        for p in &self.parts {
            let (mine, rest) = split_views(views, p.stepper.x().len());
            p.show(mine.0, mine.1, mine.2);
            views = rest;
        }
    }

    /// Fills the contact search's view with the curves not in `skip`.
    fn fill_view(&mut self, skip: &[bool]) -> (Vec<f64>, Vec<f64>) {
        self.start.clear();
        self.len.clear();
        self.owner.clear();
        let (mut x, mut y) = (std::mem::take(&mut self.x), std::mem::take(&mut self.y));
        x.clear();
        y.clear();
        for (k, p) in self.parts.iter().enumerate() {
            if skip[k] {
                continue;
            }
            self.start.push(x.len());
            self.len.push(p.stepper.x().len());
            self.owner.push(k);
            push_oriented(&mut x, p.stepper.x(), p.hole);
            push_oriented(&mut y, p.stepper.y(), p.hole);
        }
        (x, y)
    }

    /// Steps every part not in `skip`, each after taking its checkpoint if `guarded` (on its
    /// own thread, as the step is): the state to put back if another part's step fails.
    /// Each part then measures its share of the watch and writes its nodes into the region's
    /// arrays (a region of several), on its thread too. Each thread takes a run of consecutive
    /// parts of about equal nodes, the measure of a curve's work, so that none waits long for
    /// the others.
    fn step_parts(&mut self, dt: f64, control: &StepControl, skip: &[bool], guarded: bool) {
        let control = *control;
        let shown = self.single().is_none();
        let watching = self.topology.mode != TopologyMode::Off;
        let one = move |p: &mut Part<S>, skip: bool, views: Views<'_>| {
            if skip {
                p.outcome = Ok(StepReport::default());
                return;
            }
            if guarded {
                p.stepper.save_into(&mut p.before);
            }
            p.outcome = p.stepper.step(dt, &control);
            if watching && p.outcome.is_ok() {
                p.watch();
            }
            if shown {
                p.show(views.0, views.1, views.2);
            }
        };
        let run = move |parts: &mut [Part<S>], skip: &[bool], mut views: Views<'_>| {
            for (p, &s) in parts.iter_mut().zip(skip) {
                let n = if shown { p.stepper.x().len() } else { 0 };
                let (mine, rest) = split_views(views, n);
                one(p, s, mine);
                views = rest;
            }
        };
        let nodes: usize = self.layout.iter().map(|p| p.nodes).sum();
        let threads = self.threads.min(self.parts.len());
        let views: Views<'_> = (&mut self.x, &mut self.y, &mut self.h);
        if threads < 2 || nodes < PARALLEL_MIN_NODES {
            run(&mut self.parts, skip, views);
            return;
        }
        std::thread::scope(|scope| {
            let (mut parts, mut skip, mut views) = (self.parts.as_mut_slice(), skip, views);
            let mut left = nodes;
            for others in (1..threads).rev() {
                // This share's parts: until their nodes reach what is left over the threads
                // left, this one included.
                let share = left / (others + 1);
                let (mut count, mut taken) = (0, 0);
                while count < parts.len() && taken < share {
                    taken += parts[count].stepper.x().len();
                    count += 1;
                }
                left -= taken;
                let (mine, rest) = std::mem::take(&mut parts).split_at_mut(count);
                let (my_skip, rest_skip) = skip.split_at(count);
                let (my_views, rest_views) = split_views(views, if shown { taken } else { 0 });
                (parts, skip, views) = (rest, rest_skip, rest_views);
                scope.spawn(move || run(mine, my_skip, my_views));
            }
            // This thread takes the last share itself instead of waiting for the others.
            run(parts, skip, views);
        });
    }

    /// Whether the nodes may have come within the contact distance since the last full
    /// search (or will within the coming step, `ahead`): always after a change of the
    /// curves, and where a fold appeared.
    fn search_due(&mut self, skip: &[bool], ahead: bool) -> bool {
        let mut seen = self.watch.parts.iter();
        for (p, _) in self.parts.iter().zip(skip).filter(|(_, &s)| !s) {
            if seen.next() != Some(&(p.id, p.stepper.x().len())) {
                return true;
            }
        }
        if seen.next().is_some() {
            return true;
        }
        if ahead {
            return self.watch.moved + 2.0 * self.watch.increment >= self.watch.slack;
        }
        let mut moved2: f64 = 0.0;
        for (p, _) in self.parts.iter().zip(skip).filter(|(_, &s)| !s) {
            if p.folded {
                return true;
            }
            moved2 = moved2.max(p.moved2);
        }
        let moved = moved2.sqrt();
        self.watch.increment = moved - self.watch.moved;
        self.watch.moved = moved;
        moved >= self.watch.slack
    }

    /// Starts watching from the view just searched: `gap` is how far the closest pair the
    /// search found within the widened distance is from touching (infinite for none).
    fn rewatch(&mut self, skip: &[bool], gap: f64) {
        self.watch.parts.clear();
        let watched = self.parts.iter().zip(skip).filter(|(_, &s)| !s);
        self.watch
            .parts
            .extend(watched.map(|(p, _)| (p.id, p.stepper.x().len())));
        for (p, _) in self.parts.iter_mut().zip(skip).filter(|(_, &s)| !s) {
            p.seen_x.clear();
            p.seen_y.clear();
            p.seen_x.extend_from_slice(p.stepper.x());
            p.seen_y.extend_from_slice(p.stepper.y());
        }
        let theta = self.topology.contact;
        // Two nodes each moving m close a pair by 2m and lengthen its segments, and so its
        // contact distance, by up to 2·theta·m: a pair `gap` short of touching cannot touch
        // before some node moved gap / (2 (1 + theta)), and a pair beyond the widened
        // distance is at least WATCH_MARGIN shortest segments short of it. (A pair found
        // near once made every step search while it stayed near: a contour held beside a
        // narrow gap of an image, the horse's legs, searched every step.)
        self.watch.slack = (WATCH_MARGIN * self.finder.shortest()).min(gap) / (2.0 * (1.0 + theta));
        self.watch.moved = 0.0;
        self.watch.increment = 0.0;
    }

    /// Puts every part the step took (not in `skip`) back to the state it saved, if it
    /// saved one (`guarded`).
    fn roll_back(&mut self, guarded: bool, skip: &[bool]) {
        if guarded {
            for (p, _) in self.parts.iter_mut().zip(skip).filter(|(_, &s)| !s) {
                // A checkpoint the same stepper just took always restores.
                let _ = p.stepper.restore(&p.before);
            }
        }
        // The step wrote the parts' new nodes into the region's arrays, and the contact
        // search may have left its view of the nodes (without the vanishing curves) there;
        // the failed step's solution is recorded from them, against the layout.
        self.refresh();
    }

    /// Keep-apart: nodes of segments that meet another curve go back to where the step
    /// found them, so the two fronts stop where they meet. Returns whether any node went
    /// back: where none did, the finder's last search (at the watch's widened distance,
    /// which holds every pair within the contact distance) is the search of the nodes as
    /// they are, which [`Self::reconnect`] then takes instead of searching again.
    fn hold_apart(&mut self, guarded: bool, skip: &[bool]) -> bool {
        let (x, y) = self.fill_view(skip);
        let layout = Layout {
            x: &x,
            y: &y,
            start: &self.start,
            len: &self.len,
        };
        let theta = self.topology.contact;
        let mut held: Vec<(usize, usize)> = Vec::new();
        let found = self
            .finder
            .find_any_order(&layout, theta + WATCH_MARGIN, NEIGHBOURS);
        for c in found {
            if c.curves.0 == c.curves.1 || !c.within(theta) {
                continue;
            }
            for (curve, node) in [(c.curves.0, c.a), (c.curves.1, c.b)] {
                for g in [node, layout.next(curve, node)] {
                    held.push((self.owner[curve], g - layout.start[curve]));
                }
            }
        }
        self.x = x;
        self.y = y;
        if held.is_empty() || !guarded {
            return false;
        }
        held.sort_unstable();
        held.dedup();
        for k in 0..self.parts.len() {
            if skip[k] {
                continue;
            }
            let mine: Vec<usize> = held.iter().filter(|h| h.0 == k).map(|h| h.1).collect();
            if mine.is_empty() {
                continue;
            }
            let part = &mut self.parts[k];
            let n = part.stepper.x().len();
            let mut now = part.stepper.checkpoint();
            for name in ["x", "y"] {
                let old = part.before.arrays.iter().find(|(key, _)| key == name);
                let new = now.arrays.iter_mut().find(|(key, _)| key == name);
                if let (Some((_, old)), Some((_, new))) = (old, new) {
                    for &i in &mine {
                        let j = if part.hole { flipped(i, n) } else { i };
                        new[j] = old[j];
                    }
                }
            }
            let _ = part.stepper.restore(&now);
        }
        true
    }

    /// Reconnects the contacts of the current nodes: `Ok(None)` when there are none, an
    /// error where a crossing is left that no reconnection resolves. `searched`: the
    /// finder's last search is of the current nodes, at the watch's widened distance.
    fn reconnect(
        &mut self,
        skip: &[bool],
        searched: bool,
    ) -> std::result::Result<Option<Changes>, Cause> {
        let (x, y) = self.fill_view(skip);
        let theta = self.topology.contact;
        let layout = Layout {
            x: &x,
            y: &y,
            start: &self.start,
            len: &self.len,
        };
        let found = if searched {
            self.finder.last()
        } else {
            self.finder
                .find_any_order(&layout, theta + WATCH_MARGIN, NEIGHBOURS)
        };
        if !found.iter().any(|c| c.within(theta)) {
            // How much nearer than the contact distance the closest pair within the widened
            // distance is (none: the widened distance bounds every pair).
            let gap = found
                .iter()
                .map(|c| c.distance - theta * c.spacing)
                .fold(f64::INFINITY, f64::min);
            self.x = x;
            self.y = y;
            self.rewatch(skip, gap);
            return Ok(None);
        }
        // The working boundary: each curve's nodes and the parts it came from (one, itself,
        // for a curve no reconnection touched).
        let mut curves: Vec<Work> = (0..self.start.len())
            .map(|c| {
                let r = self.start[c]..self.start[c] + self.len[c];
                Work {
                    x: x[r.clone()].to_vec(),
                    y: y[r].to_vec(),
                    origins: vec![self.owner[c]],
                    original: true,
                }
            })
            .collect();
        self.x = x;
        self.y = y;
        let mode = self.topology.mode;
        let mut removed = vec![false; self.parts.len()];
        for round in 0..MAX_ROUNDS {
            let (wx, wy, start, len) = joined(&curves);
            let spacing: Vec<f64> = curves
                .iter()
                .map(|c| crate::geometry::length(&c.x, &c.y) / c.x.len() as f64)
                .collect();
            let layout = Layout {
                x: &wx,
                y: &wy,
                start: &start,
                len: &len,
            };
            // The first round takes every contact; later ones only the crossings left.
            let theta = if round == 0 { theta } else { 0.0 };
            let contacts: Vec<_> = self
                .finder
                .find(&layout, theta, NEIGHBOURS)
                .iter()
                .filter(|c| c.within(theta))
                .copied()
                .collect();
            let reconnected = reconnect::reconnect(&layout, &contacts, &spacing, mode);
            let Some(result) =
                reconnected.map_err(|e| Cause::UnresolvedContact { x: e.x, y: e.y })?
            else {
                break;
            };
            let mut next = Vec::with_capacity(curves.len());
            let mut old = Vec::with_capacity(curves.len());
            for (c, curve) in curves.into_iter().enumerate() {
                if result.replaced[c] {
                    for &p in &curve.origins {
                        removed[p] = true;
                    }
                    old.push(curve);
                } else {
                    next.push(curve);
                    old.push(Work::default());
                }
            }
            for Loop { x, y, parents } in result.loops {
                let mut origins: Vec<usize> = parents
                    .iter()
                    .flat_map(|&c| old[c].origins.iter().copied())
                    .collect();
                origins.sort_unstable();
                origins.dedup();
                next.push(Work {
                    x,
                    y,
                    origins,
                    original: false,
                });
            }
            curves = next;
        }
        // A crossing left is an overlap no change resolved, whether reconnections were made
        // (and left it) or none was allowed (keep-apart's distinct curves, which went through
        // each other within the step further than holding their contacts back can undo).
        let (wx, wy, start, len) = joined(&curves);
        let layout = Layout {
            x: &wx,
            y: &wy,
            start: &start,
            len: &len,
        };
        if let Some(c) = self.finder.find(&layout, 0.0, NEIGHBOURS).first() {
            return Err(Cause::UnresolvedContact {
                x: wx[c.a],
                y: wy[c.a],
            });
        }
        if !removed.contains(&true) {
            return Ok(None);
        }
        let added = curves.into_iter().filter(|c| !c.original).collect();
        Ok(Some(Changes { removed, added }))
    }

    /// [`Stepper::step`], with `vanishing` a buffer for the curves that vanish within `dt`.
    fn step_region(
        &mut self,
        dt: f64,
        control: &StepControl,
        vanishing: &mut Vec<bool>,
    ) -> std::result::Result<StepReport, Cause> {
        let watching = self.topology.mode != TopologyMode::Off;
        // An adaptive run's steps grow where the error allows, which a front moving at a
        // constant speed always does: the contact search must still see the fronts before
        // they pass through each other, so such a step moves no node further than a quarter
        // of the contact distance (two fronts then close at most half of it in a step). And
        // a curve shorter than one node spacing of the longest curve is below the region's
        // resolution and vanishes: its steps, ever shorter as it shrinks, would otherwise set
        // the region's (a fixed run's step leaves it to the collapse test).
        let limited = watching && control.adaptive_iteration().is_some();
        let resolution = if limited { self.record_before() } else { 0.0 };
        vanishing.clear();
        vanishing.extend(self.parts.iter().enumerate().map(|(k, p)| {
            p.stepper.is_collapsing(dt) || (limited && self.before_lengths[k] < resolution)
        }));
        let vanishing: &[bool] = vanishing;
        // What a failure puts back: every part's state where there are several; for one
        // curve, only on a step whose contact search may change it (a search skipped by the
        // prediction but due after the step runs all the same, without that guard).
        let guarded =
            self.parts.len() > 1 || limited || (watching && self.search_due(vanishing, true));
        self.step_parts(dt, control, vanishing, guarded);
        let mut report = StepReport::default();
        let mut failure = None;
        for p in &mut self.parts {
            match std::mem::replace(&mut p.outcome, Ok(StepReport::default())) {
                Ok(r) => {
                    report.solves += r.solves;
                    report.condition_violations += r.condition_violations;
                    report.sweeps += r.sweeps;
                }
                Err(cause) => {
                    failure.get_or_insert(cause);
                }
            }
        }
        if let Some(cause) = failure.or_else(|| {
            limited
                .then(|| self.too_far(vanishing, resolution))
                .flatten()
        }) {
            self.roll_back(guarded, vanishing);
            return Err(cause);
        }
        self.time += dt;
        let due = watching && self.search_due(vanishing, false);
        let changes = match self.topology.mode {
            _ if !due => None,
            TopologyMode::Off => None,
            TopologyMode::On | TopologyMode::KeepApart => {
                let searched = self.topology.mode == TopologyMode::KeepApart
                    && !self.hold_apart(guarded, vanishing);
                match self.reconnect(vanishing, searched) {
                    Ok(changes) => changes,
                    Err(cause) => {
                        self.time -= dt;
                        self.roll_back(guarded, vanishing);
                        return Err(cause);
                    }
                }
            }
        };
        let (logged, born) = (self.events.len(), self.lineage.len());
        for (p, _) in self.parts.iter().zip(vanishing).filter(|(_, &v)| v) {
            self.events.push(TopologyEvent {
                time: self.time,
                kind: EventKind::Vanished,
                parents: vec![p.id],
                children: Vec::new(),
            });
        }
        // The parts' steps wrote their nodes into the region's arrays: only a change of the
        // curves, or nodes held back (keep-apart), asks for them to be written anew.
        let changed = changes.is_some() || vanishing.contains(&true);
        if changed {
            let changes = changes.unwrap_or_else(|| Changes {
                removed: vec![false; self.parts.len()],
                added: Vec::new(),
            });
            if let Err(e) = self.apply(changes, vanishing) {
                self.events.truncate(logged);
                self.lineage.truncate(born);
                self.time -= dt;
                self.roll_back(guarded, vanishing);
                return Err(Cause::Degenerate(format!(
                    "a curve left by a topological change cannot be stepped: {e}"
                )));
            }
        }
        if changed || self.topology.mode == TopologyMode::KeepApart {
            self.refresh();
        }
        Ok(report)
    }

    /// Puts the changes in place: new steppers (made before anything is removed, so that a
    /// maker's failure leaves the region as it was), events and lineage.
    fn apply(&mut self, changes: Changes, vanishing: &[bool]) -> Result<()> {
        let mut fresh = Vec::with_capacity(changes.added.len());
        for w in &changes.added {
            let curve = Curve::new(w.x.clone(), w.y.clone())?;
            let hole = !curve.is_counter_clockwise();
            let stepper = if hole {
                (self.make)(&curve.reversed(), true)?
            } else {
                (self.make)(&curve, false)?
            };
            fresh.push((hole, stepper));
        }
        let time = self.time;
        // Groups of parts joined by the curves made of them, each one event.
        let mut group: Vec<usize> = (0..self.parts.len()).collect();
        fn root(group: &mut [usize], mut p: usize) -> usize {
            while group[p] != p {
                group[p] = group[group[p]];
                p = group[p];
            }
            p
        }
        for w in &changes.added {
            for pair in w.origins.windows(2) {
                let (a, b) = (root(&mut group, pair[0]), root(&mut group, pair[1]));
                group[a] = b;
            }
        }
        let mut ids: Vec<Option<u64>> = vec![None; fresh.len()];
        for p in 0..self.parts.len() {
            if !changes.removed[p] || root(&mut group, p) != p {
                continue;
            }
            let parents: Vec<usize> = (0..self.parts.len())
                .filter(|&q| changes.removed[q] && root(&mut group, q) == p)
                .collect();
            let children: Vec<usize> = (0..fresh.len())
                .filter(|&k| root(&mut group, changes.added[k].origins[0]) == p)
                .collect();
            let parent_ids: Vec<u64> = parents.iter().map(|&q| self.parts[q].id).collect();
            if let ([q], [k]) = (parents.as_slice(), children.as_slice()) {
                // Only slivers or an overtaken tail came off: the same curve goes on.
                ids[*k] = Some(self.parts[*q].id);
                continue;
            }
            let mut child_ids = Vec::new();
            for &k in &children {
                let id = self.next_id;
                self.next_id += 1;
                ids[k] = Some(id);
                child_ids.push(id);
                self.lineage.push(Lineage {
                    id,
                    parents: parent_ids.clone(),
                    born: time,
                });
            }
            let new_hole = parents.iter().all(|&q| !self.parts[q].hole)
                && children.iter().any(|&k| fresh[k].0);
            let kind = if children.is_empty() {
                EventKind::Vanished
            } else if parents.len() > 1 {
                EventKind::Merge
            } else if new_hole {
                EventKind::HoleCreated
            } else {
                EventKind::Split
            };
            self.events.push(TopologyEvent {
                time,
                kind,
                parents: parent_ids.clone(),
                children: child_ids.clone(),
            });
            if kind == EventKind::Merge && new_hole {
                self.events.push(TopologyEvent {
                    time,
                    kind: EventKind::HoleCreated,
                    parents: parent_ids,
                    children: child_ids,
                });
            }
        }
        let mut k = 0;
        self.parts.retain(|_| {
            let keep = !changes.removed[k] && !vanishing[k];
            k += 1;
            keep
        });
        for ((hole, stepper), id) in fresh.into_iter().zip(ids) {
            let id = id.unwrap_or_else(|| {
                let id = self.next_id;
                self.next_id += 1;
                id
            });
            self.parts.push(Part::new(id, hole, stepper));
        }
        Ok(())
    }
}

/// Lists of lists as two arrays: the values one after another, and each list's length.
fn flattened<'a>(lists: impl Iterator<Item = &'a [u64]>) -> (Vec<f64>, Vec<f64>) {
    let (mut values, mut counts) = (Vec::new(), Vec::new());
    for list in lists {
        values.extend(list.iter().map(|&v| v as f64));
        counts.push(list.len() as f64);
    }
    (values, counts)
}

/// The lists [`flattened`] wrote.
fn unflattened(values: &[f64], counts: &[f64]) -> Result<Vec<Vec<u64>>> {
    let mut start = 0;
    let mut lists = Vec::with_capacity(counts.len());
    for &count in counts {
        let end = start + count as usize;
        let list = values.get(start..end).ok_or_else(|| {
            Error::Unsupported("the region's checkpoint has a damaged event log".to_owned())
        })?;
        lists.push(list.iter().map(|&v| v as u64).collect());
        start = end;
    }
    Ok(lists)
}

/// Adds the event log and lineage to a region's checkpoint, as arrays (ids are below 2⁵³,
/// exact as doubles).
fn write_history(
    checkpoint: Checkpoint,
    events: &[TopologyEvent],
    lineage: &[Lineage],
) -> Checkpoint {
    let times: Vec<f64> = events.iter().map(|e| e.time).collect();
    let kinds: Vec<f64> = events.iter().map(|e| e.kind.code()).collect();
    let (parents, parent_counts) = flattened(events.iter().map(|e| e.parents.as_slice()));
    let (children, child_counts) = flattened(events.iter().map(|e| e.children.as_slice()));
    let ids: Vec<f64> = lineage.iter().map(|l| l.id as f64).collect();
    let born: Vec<f64> = lineage.iter().map(|l| l.born).collect();
    let (origins, origin_counts) = flattened(lineage.iter().map(|l| l.parents.as_slice()));
    checkpoint
        .array("event_times", &times)
        .array("event_kinds", &kinds)
        .array("event_parents", &parents)
        .array("event_parent_counts", &parent_counts)
        .array("event_children", &children)
        .array("event_child_counts", &child_counts)
        .array("lineage_ids", &ids)
        .array("lineage_born", &born)
        .array("lineage_parents", &origins)
        .array("lineage_parent_counts", &origin_counts)
}

/// The event log and lineage [`write_history`] added.
fn read_history(checkpoint: &Checkpoint) -> Result<(Vec<TopologyEvent>, Vec<Lineage>)> {
    let array = |name: &str| {
        checkpoint
            .arrays
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
            .ok_or_else(|| Error::Unsupported(format!("the region's checkpoint has no {name}")))
    };
    let parents = unflattened(array("event_parents")?, array("event_parent_counts")?)?;
    let children = unflattened(array("event_children")?, array("event_child_counts")?)?;
    let (times, kinds) = (array("event_times")?, array("event_kinds")?);
    let events = times
        .iter()
        .zip(kinds)
        .zip(parents.into_iter().zip(children))
        .map(|((&time, &kind), (parents, children))| {
            Ok(TopologyEvent {
                time,
                kind: EventKind::from_code(kind)?,
                parents,
                children,
            })
        })
        .collect::<Result<_>>()?;
    let origins = unflattened(array("lineage_parents")?, array("lineage_parent_counts")?)?;
    let lineage = array("lineage_ids")?
        .iter()
        .zip(array("lineage_born")?)
        .zip(origins)
        .map(|((&id, &born), parents)| Lineage {
            id: id as u64,
            parents,
            born,
        })
        .collect();
    Ok((events, lineage))
}

/// A curve of the working boundary while contacts are reconnected.
#[derive(Debug, Clone, Default)]
struct Work {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Indices of the region's parts it is made of.
    origins: Vec<usize>,
    /// Whether it is one of those parts, untouched.
    original: bool,
}

/// What a reconnection changes: the parts it replaces and the curves that take their place.
struct Changes {
    removed: Vec<bool>,
    added: Vec<Work>,
}

type Joined = (Vec<f64>, Vec<f64>, Vec<usize>, Vec<usize>);

/// The working curves as one array of nodes, with where each starts and its length.
fn joined(curves: &[Work]) -> Joined {
    let (mut x, mut y, mut start, mut len) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for c in curves {
        start.push(x.len());
        len.push(c.x.len());
        x.extend_from_slice(&c.x);
        y.extend_from_slice(&c.y);
    }
    (x, y, start, len)
}

impl<S: Stepper + Send> Stepper for RegionStepper<S> {
    fn x(&self) -> &[f64] {
        self.single().map_or(&self.x, Stepper::x)
    }

    fn y(&self) -> &[f64] {
        self.single().map_or(&self.y, Stepper::y)
    }

    /// Every curve's step, the curves that vanish within `dt` dropped (an event each),
    /// then the contacts reconnected. Any failure puts every curve back as it was.
    fn step(&mut self, dt: f64, control: &StepControl) -> std::result::Result<StepReport, Cause> {
        self.show_region()?;
        // The flags live in the region between steps, so that a step allocates nothing.
        let mut vanishing = std::mem::take(&mut self.vanishing);
        let result = self.step_region(dt, control, &mut vanishing);
        self.vanishing = vanishing;
        result
    }

    /// A region of one outer curve is that curve's stepper (its nodes are the stepper's);
    /// a region of several curves keeps its half steps, and so does one whose contacts are
    /// held apart (the extrapolation of two held positions need not keep them apart).
    fn extrapolates(&self) -> bool {
        match self.parts.as_slice() {
            [part] => {
                !part.hole
                    && self.topology.mode != TopologyMode::KeepApart
                    && part.stepper.extrapolates()
            }
            _ => false,
        }
    }

    fn accept_extrapolation(&mut self, x: &[f64], y: &[f64]) -> std::result::Result<(), Cause> {
        debug_assert!(self.extrapolates());
        match self.parts.as_mut_slice() {
            [part] => part.stepper.accept_extrapolation(x, y),
            _ => Ok(()),
        }
    }

    fn spacing_ratio(&self) -> f64 {
        self.parts
            .iter()
            .map(|p| p.stepper.spacing_ratio())
            .reduce(f64::min)
            .unwrap_or(f64::NAN)
    }

    /// Whether the whole region vanishes within `dt` (every curve does).
    fn is_collapsing(&self, dt: f64) -> bool {
        self.parts.iter().all(|p| p.stepper.is_collapsing(dt))
    }

    fn system_lengths(&self) -> &[f64] {
        self.single().map_or(&self.h, Stepper::system_lengths)
    }

    /// The stepper's own for a region of one outer curve (a run of one curve continues as
    /// it always did) unless asked for the region's form
    /// ([`RegionStepper::with_region_checkpoints`]); for several, every curve's under `<k>:`
    /// with its id and side, and the history.
    fn checkpoint(&self) -> Checkpoint {
        match self.single() {
            Some(single) if !self.region_checkpoints => single.checkpoint(),
            _ => self.region_checkpoint(),
        }
    }

    /// Always the region's form: an adaptive run's attempt may split or merge curves, and
    /// the state it returns to must bring back the curves as they were.
    fn save_into(&self, into: &mut Checkpoint) {
        *into = self.region_checkpoint();
    }

    fn restore(&mut self, checkpoint: &Checkpoint) -> Result<()> {
        if !checkpoint.kind.starts_with("region:") {
            if self.single().is_none() {
                return Err(Error::Unsupported(format!(
                    "a checkpoint of one curve (\"{}\") cannot be restored into a region of {} \
                     curves",
                    checkpoint.kind,
                    self.parts.len()
                )));
            }
            self.parts[0].stepper.restore(checkpoint)?;
            self.watch = Watch::default();
            self.refresh();
            return Ok(());
        }
        let count = checkpoint.read_number("curves")? as usize;
        let mut owns = Vec::with_capacity(count);
        for k in 0..count {
            let prefix = format!("{k}:");
            let part = |name: &str| checkpoint.read_number(&format!("{prefix}{name}"));
            let (id, hole) = (part("id")? as u64, part("hole")? != 0.0);
            let mut own = Checkpoint::new(checkpoint.kind.trim_start_matches("region:"));
            own.arrays = checkpoint
                .arrays
                .iter()
                .filter_map(|(n, v)| Some((n.strip_prefix(&prefix)?.to_owned(), v.clone())))
                .collect();
            own.numbers = checkpoint
                .numbers
                .iter()
                .filter_map(|(n, v)| Some((n.strip_prefix(&prefix)?.to_owned(), *v)))
                .collect();
            owns.push((id, hole, own));
        }
        // The same curves as now (a rejected attempt that changed no topology): each part
        // is put back in place; otherwise the curves are made anew from their nodes.
        let same = owns.len() == self.parts.len()
            && owns.iter().zip(&self.parts).all(|((id, hole, own), p)| {
                *id == p.id
                    && *hole == p.hole
                    && own
                        .arrays
                        .iter()
                        .find(|(n, _)| n == "x")
                        .is_some_and(|(_, x)| x.len() == p.stepper.x().len())
            });
        if same {
            for ((_, _, own), p) in owns.iter().zip(&mut self.parts) {
                p.stepper.restore(own)?;
            }
        } else {
            let mut parts = Vec::with_capacity(owns.len());
            for (id, hole, own) in &owns {
                let nodes = |name: &str| {
                    own.arrays
                        .iter()
                        .find(|(n, _)| n == name)
                        .map(|(_, v)| v.as_slice())
                        .ok_or_else(|| {
                            Error::Unsupported(format!("the region's checkpoint has no {name}"))
                        })
                };
                let curve = Curve::from_slices(nodes("x")?, nodes("y")?)?;
                let mut stepper = (self.make)(&curve, *hole)?;
                stepper.restore(own)?;
                parts.push(Part::new(*id, *hole, stepper));
            }
            self.parts = parts;
        }
        self.time = checkpoint.read_number("time")?;
        self.next_id = checkpoint.read_number("next_id")? as u64;
        // Events and lineage of an attempt that is taken back go with it; a continued run
        // takes those of the run it continues.
        (self.events, self.lineage) = read_history(checkpoint)?;
        self.watch = Watch::default();
        self.refresh();
        Ok(())
    }

    fn order(&self) -> u32 {
        self.parts
            .iter()
            .map(|p| p.stepper.order())
            .min()
            .unwrap_or(1)
    }

    fn time_to_move(&self, distance: f64) -> Option<f64> {
        self.parts
            .iter()
            .filter_map(|p| p.stepper.time_to_move(distance))
            .reduce(f64::min)
    }

    fn curves(&self) -> Option<&[CurvePart]> {
        Some(&self.layout)
    }
}
