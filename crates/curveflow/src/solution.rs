//! What a run returns: saved states, their diagnostics, counters and why it ended.

/// Why a run ended without an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The final time was reached.
    TEnd,
    /// The curve shrank to a point (it would vanish within the next step).
    Collapsed,
    /// The observer asked to stop.
    Callback,
    /// The region stopped moving ([`crate::RunOptions::stationary`]).
    Stationary,
}

impl StopReason {
    /// The name used in the Python API and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::TEnd => "t_end",
            Self::Collapsed => "collapsed",
            Self::Callback => "callback",
            Self::Stationary => "stationary",
        }
    }
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Counters over the whole run (all steps, saved or not).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// Completed time steps (a halved step counts once).
    pub steps: usize,
    /// Linear solves (explicit steps count zero).
    pub solves: usize,
    /// Solves whose matrix failed the diagonal-dominance condition (3.6)/(3.15).
    pub condition_violations: usize,
    /// Times a step was split in two because of that condition.
    pub halvings: usize,
    /// Sweeps of iterative linear solvers (Gauss–Seidel), over all steps.
    pub sweeps: usize,
    /// Linear solves of every step, in order.
    pub step_solves: Vec<u32>,
    /// An adaptive run's rejected attempts, by reason (all zero with fixed steps).
    pub rejected: crate::step_size::Rejections,
    /// An adaptive run's accepted step sizes, in order (empty with fixed steps; when the run
    /// keeps no states each saved state's [`crate::SavedState::step_sizes`] has them).
    pub step_sizes: Vec<f64>,
}

/// Saved states of a run and their diagnostics; all per-state vectors are aligned.
#[derive(Clone, Default, PartialEq)]
pub struct Solution {
    /// Times of the saved states.
    pub times: Vec<f64>,
    /// x coordinates of each saved state.
    pub x: Vec<Vec<f64>>,
    /// y coordinates of each saved state.
    pub y: Vec<Vec<f64>>,
    /// Fourth-order area (4.7), the area the papers report for paper 1.
    pub area: Vec<f64>,
    /// Polygon area (4.8).
    pub polygon_area: Vec<f64>,
    /// Polygon length.
    pub length: Vec<f64>,
    /// Shortest over longest local length of the scheme (segment lengths, or `r = exp η`).
    pub spacing_ratio: Vec<f64>,
    /// Linear solves of the step that produced each saved state (0 for the initial one).
    pub solves: Vec<u32>,
    /// The curves of each saved state of a region run (ids, node counts, holes), whose
    /// nodes `x` and `y` hold curve after curve; empty for a run of one curve.
    pub curves: Vec<Vec<crate::CurvePart>>,
    /// A region run's event log ([`crate::RegionStepper::finish`] fills it).
    pub events: Vec<crate::TopologyEvent>,
    /// Where each curve of a region run came from ([`crate::RegionStepper::finish`]).
    pub lineage: Vec<crate::Lineage>,
    /// Run counters.
    pub stats: Stats,
    /// Whether the input curve was clockwise and was reversed before the run.
    pub reoriented: bool,
    /// Why the run ended; `None` only inside a breakdown.
    pub stop: Option<StopReason>,
    /// The stepper's state at the end (the last good state of a breakdown): what a
    /// continuation of the run starts from.
    pub checkpoint: crate::Checkpoint,
}

/// A summary: a solution holds every saved state, far too much to print.
impl std::fmt::Debug for Solution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solution")
            .field("states", &self.times.len())
            .field("nodes", &self.x.first().map_or(0, Vec::len))
            .field("t_last", &self.times.last())
            .field("steps", &self.stats.steps)
            .field("solves", &self.stats.solves)
            .field("stop", &self.stop)
            .finish_non_exhaustive()
    }
}
