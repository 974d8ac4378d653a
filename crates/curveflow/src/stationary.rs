//! The stopping rule "the region has stopped moving" ([`Stationary`]).

use crate::error::{Error, Result};
use crate::region::{node_ranges, CurvePart};

/// The stopping rule "the region has stopped moving": a property of the run, evaluated by the
/// time loop after every accepted step, for one curve and for a region alike.
///
/// Time is cut into blocks of `window / 2` (and an even number of steps); at the end of
/// every block each node's position is averaged over the block's steps, and the measure, in
/// lengths per unit time, is the largest normal move between the last two blocks' averages:
/// `max_i |(r̄_i,new − r̄_i,old) · N_i| / (t̄_new − t̄_old)`, `N_i` the unit normal of the
/// newest polygon at node `i` (from its two neighbours), `t̄` the blocks' mean times. The run
/// stops once the measure is below `tol`, which takes at least `window` time units.
///
/// - The normal part only: the redistribution slides nodes along the curve, which does not
///   move the region.
/// - The averages over an even number of steps: an explicit force makes a node on a steep
///   image edge step to and fro every other step, which then cancels, so a boundary that
///   only flickers about its place counts as still.
/// - The largest value: a finger growing into a narrow gap while the rest is still moves the
///   region, where its area or centroid would hardly change.
///
/// A block averages the nodes of one layout (the node counts of the region's curves, which
/// tell its curves apart): when the layout changes (a merge, a split, a curve vanishing or
/// gaining nodes) the blocks start afresh. A continued run (`first_step > 0`) starts them
/// afresh too: a checkpoint carries the stepper's state, not the rule's.
///
/// The settings: stop once the measure over the last `window` time units is below `tol`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stationary {
    /// Time the measure looks back over: two blocks of `window / 2`.
    pub window: f64,
    /// Largest normal speed (lengths per unit time) of a region that has stopped.
    pub tol: f64,
}

impl Stationary {
    /// Refuses a window or tolerance that is not finite and > 0 (a zero window would compare
    /// single steps, which the averages are there to avoid; an infinite one never stops).
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("stationary.window", self.window),
            ("stationary.tol", self.tol),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidParameter {
                    name,
                    value,
                    allowed: "the stationary rule's window and tol must be finite and > 0",
                });
            }
        }
        Ok(())
    }
}

/// The rule's state along a run: the current block's sums and the previous block's averages,
/// per node. Its buffers are sized at the first step of each layout, so that a step of an
/// unchanged layout allocates nothing.
#[derive(Debug, Clone)]
pub struct StationaryMeasure {
    rule: Stationary,
    /// Node counts of the curves the blocks average.
    layout: Vec<usize>,
    /// Whether the blocks hold anything (false before the first step and after a change of layout).
    started: bool,
    block_start: f64,
    steps: usize,
    t_sum: f64,
    x_sum: Vec<f64>,
    y_sum: Vec<f64>,
    /// The previous block's mean time, `None` before a block of this layout is complete.
    previous_time: Option<f64>,
    previous_x: Vec<f64>,
    previous_y: Vec<f64>,
    rate: Option<f64>,
}

impl StationaryMeasure {
    /// A measure with no block yet; `rule` must have passed [`Stationary::validate`].
    pub fn new(rule: Stationary) -> Self {
        Self {
            rule,
            layout: Vec::new(),
            started: false,
            block_start: 0.0,
            steps: 0,
            t_sum: 0.0,
            x_sum: Vec::new(),
            y_sum: Vec::new(),
            previous_time: None,
            previous_x: Vec::new(),
            previous_y: Vec::new(),
            rate: None,
        }
    }

    /// The measure between the last two complete blocks of the current layout (`None` before
    /// there are two).
    pub fn rate(&self) -> Option<f64> {
        self.rate
    }

    /// Adds the state after an accepted step (`curves` as [`crate::Stepper::curves`]: `None`
    /// for one curve); `true` once the region has stopped moving. An empty region (every
    /// curve vanished) is skipped.
    pub fn observe(
        &mut self,
        time: f64,
        x: &[f64],
        y: &[f64],
        curves: Option<&[CurvePart]>,
    ) -> bool {
        if x.is_empty() {
            return false;
        }
        if !self.started || !self.same_layout(x.len(), curves) {
            self.restart(time, x.len(), curves);
        }
        self.t_sum += time;
        for (sum, v) in self.x_sum.iter_mut().zip(x) {
            *sum += v;
        }
        for (sum, v) in self.y_sum.iter_mut().zip(y) {
            *sum += v;
        }
        self.steps += 1;
        if time - self.block_start < 0.5 * self.rule.window || self.steps % 2 != 0 {
            return false;
        }
        let k = self.steps as f64;
        let block_time = self.t_sum / k;
        let largest = self
            .previous_time
            .map(|_| self.largest_move(x, y, curves, k));
        for (sum, previous) in self.x_sum.iter_mut().zip(&mut self.previous_x) {
            *previous = *sum / k;
            *sum = 0.0;
        }
        for (sum, previous) in self.y_sum.iter_mut().zip(&mut self.previous_y) {
            *previous = *sum / k;
            *sum = 0.0;
        }
        let previous_time = self.previous_time.replace(block_time);
        self.block_start = time;
        self.t_sum = 0.0;
        self.steps = 0;
        let (Some(largest), Some(previous_time)) = (largest, previous_time) else {
            return false;
        };
        let rate = largest / (block_time - previous_time);
        self.rate = Some(rate);
        rate < self.rule.tol
    }

    /// Whether `curves` (or one curve of `nodes`) is the layout the blocks average.
    fn same_layout(&self, nodes: usize, curves: Option<&[CurvePart]>) -> bool {
        match curves {
            Some(parts) => {
                parts.len() == self.layout.len()
                    && parts.iter().zip(&self.layout).all(|(p, &n)| p.nodes == n)
            }
            None => self.layout.len() == 1 && self.layout[0] == nodes,
        }
    }

    /// Starts the blocks afresh at `time` for a new layout, sizing the buffers to it.
    fn restart(&mut self, time: f64, nodes: usize, curves: Option<&[CurvePart]>) {
        self.layout.clear();
        match curves {
            Some(parts) => self.layout.extend(parts.iter().map(|p| p.nodes)),
            None => self.layout.push(nodes),
        }
        for buffer in [
            &mut self.x_sum,
            &mut self.y_sum,
            &mut self.previous_x,
            &mut self.previous_y,
        ] {
            buffer.clear();
            buffer.resize(nodes, 0.0);
        }
        self.started = true;
        self.block_start = time;
        self.steps = 0;
        self.t_sum = 0.0;
        self.previous_time = None;
        self.rate = None;
    }

    /// The largest normal move between the previous block's averages and this one's (sums
    /// over `k` steps), the normals those of the polygon `(x, y)` of each curve.
    fn largest_move(&self, x: &[f64], y: &[f64], curves: Option<&[CurvePart]>, k: f64) -> f64 {
        let whole = [CurvePart {
            id: 0,
            nodes: x.len(),
            hole: false,
        }];
        let mut largest = 0.0_f64;
        for range in node_ranges(curves.unwrap_or(&whole)) {
            let (start, end) = (range.start, range.end);
            for i in range {
                let after = if i + 1 == end { start } else { i + 1 };
                let before = if i == start { end - 1 } else { i - 1 };
                let tx = x[after] - x[before];
                let ty = y[after] - y[before];
                let chord = tx.hypot(ty);
                let dx = self.x_sum[i] / k - self.previous_x[i];
                let dy = self.y_sum[i] / k - self.previous_y[i];
                let normal = (dx * ty - dy * tx).abs() / if chord > 0.0 { chord } else { 1.0 };
                largest = largest.max(normal);
            }
        }
        largest
    }
}
