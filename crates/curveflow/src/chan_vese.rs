//! The Chan–Vese region force of image segmentation:
//! `f = speed · clip((λ2 (I − c_out)² − λ1 (I − c_in)²) / (c_in − c_out)², −1, 1)`.
//!
//! `λ2 (I − c_out)² − λ1 (I − c_in)²` is the region term of the Chan–Vese functional's
//! gradient flow (Chan & Vese 2001): positive (the curve expands) where a pixel is closer to
//! the inside mean `c_in` than to the outside mean `c_out`. Divided by `(c_in − c_out)²` it is
//! +1 at `I = c_in` and −1 at `I = c_out` whatever the contrast, so `speed` is a speed in
//! pixels per unit time and the time step a distance; the clip bounds the pixels beyond the
//! two means (noise, and the first steps, when the means are close). The division by a
//! positive number leaves the sign, and so the steady state of the region term, as it is.
//!
//! `I` is the image read at the nodes by bilinear interpolation. The means are those of the
//! whole region, every curve of it, while each curve's stepper evaluates its force with its
//! own nodes only: the forces of a region's curves share one state, which the region's
//! [`BeforeStep`] hook ([`ChanVeseForce::before_step`]) sets from every curve before each
//! step ([`RegionStatistics`], Green's theorem, linear in the nodes), and every curve's
//! evaluation in that step then uses it. One curve is the region of one curve, by the same
//! path.

use std::ops::Range;
use std::sync::{Arc, Mutex, PoisonError};

use crate::error::{Cause, Error, Result};
use crate::force::DrivingForce;
use crate::region::{node_ranges, BeforeStep};
use crate::region_statistics::RegionStatistics;

/// What the inside of a contour is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Polarity {
    /// Whatever the initial contour encloses: `c_in` is the mean measured inside.
    Auto,
    /// The brighter of the two regions: `c_in` is the larger mean, whichever side it was
    /// measured on, so the inside cannot turn into the background whatever the initial
    /// contour enclosed.
    Bright,
    /// The darker of the two regions.
    Dark,
}

impl Polarity {
    /// Every polarity, the default first.
    pub const ALL: [Self; 3] = [Self::Auto, Self::Bright, Self::Dark];

    /// The name the Python layer spells.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Bright => "bright",
            Self::Dark => "dark",
        }
    }

    /// The polarity of a name.
    pub fn from_name(name: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| {
                Error::Unsupported(format!(
                    "unknown polarity {name:?}: choose one of \"auto\", \"bright\", \"dark\""
                ))
            })
    }

    /// `(c_in, c_out)` as measured, ordered by the polarity.
    fn order(self, (inside, outside): (f64, f64)) -> (f64, f64) {
        match self {
            Self::Bright if inside < outside => (outside, inside),
            Self::Dark if inside > outside => (outside, inside),
            _ => (inside, outside),
        }
    }
}

/// The numbers of a [`ChanVeseForce`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChanVeseParameters {
    /// The largest speed, pixels per unit time (> 0): the force at a pixel equal to a mean.
    pub speed: f64,
    /// The weight of the inside term (λ1 ≥ 0).
    pub lambda1: f64,
    /// The weight of the outside term (λ2 ≥ 0).
    pub lambda2: f64,
    /// What the inside is.
    pub polarity: Polarity,
    /// Pixels (> 0) outside the image over which the force falls linearly from its value on
    /// the border to `−speed`.
    ///
    /// A contour pressed against the border by an object that touches it then settles just
    /// outside, where the two balance. A wall that drops at once to `−speed` throws such
    /// nodes to and fro by a whole step; this ramp is monotone for time steps below
    /// `border / (2 speed)` (the explicit force's stability on a slope of `2 speed / border`).
    pub border: f64,
}

impl ChanVeseParameters {
    /// λ1 = λ2 = 1, [`Polarity::Auto`] and a border of 4 pixels, at `speed`.
    pub fn new(speed: f64) -> Self {
        Self {
            speed,
            lambda1: 1.0,
            lambda2: 1.0,
            polarity: Polarity::Auto,
            border: 4.0,
        }
    }

    fn validate(&self) -> Result<()> {
        let checks = [
            (
                "speed",
                self.speed,
                self.speed > 0.0,
                "the speed must be positive",
            ),
            (
                "lambda1",
                self.lambda1,
                self.lambda1 >= 0.0,
                "λ1 must be 0 or more",
            ),
            (
                "lambda2",
                self.lambda2,
                self.lambda2 >= 0.0,
                "λ2 must be 0 or more",
            ),
            (
                "border",
                self.border,
                self.border > 0.0,
                "the border ramp's width must be positive",
            ),
        ];
        match checks.into_iter().find(|c| !(c.1.is_finite() && c.2)) {
            Some((name, value, _, allowed)) => Err(Error::InvalidParameter {
                name,
                value,
                allowed,
            }),
            None => Ok(()),
        }
    }
}

/// What the forces of a region's curves share.
#[derive(Debug)]
struct Model {
    statistics: RegionStatistics,
    parameters: ChanVeseParameters,
    /// The smallest `|c_in − c_out|` divided by: a millionth of the image's spread, so that
    /// the first steps of a start with no contrast move by the clipped region term instead
    /// of dividing by zero.
    min_contrast: f64,
    /// `(c_in, c_out)` of the region last observed, ordered by the polarity.
    means: Mutex<Option<(f64, f64)>>,
}

/// The Chan–Vese force on one image. Clones share the image, its row primitive and the
/// means: a region's curves each evaluate a clone, and [`Self::before_step`] sets the means
/// of them all.
#[derive(Debug, Clone)]
pub struct ChanVeseForce(Arc<Model>);

impl ChanVeseForce {
    /// The force on the image of `statistics` (see [`ChanVeseParameters`] for what is
    /// allowed).
    pub fn new(statistics: RegionStatistics, parameters: ChanVeseParameters) -> Result<Self> {
        parameters.validate()?;
        let values = statistics.image().values();
        let (low, high) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                (l.min(v), h.max(v))
            });
        Ok(Self(Arc::new(Model {
            statistics,
            parameters,
            min_contrast: 1e-6 * (high - low),
            means: Mutex::new(None),
        })))
    }

    /// Takes the means of the region whose curves' nodes follow one another in `(x, y)` in
    /// the node ranges `curves` (outer curves counter-clockwise, holes clockwise), for every
    /// evaluation until the next observation; returns them, ordered by the polarity.
    pub fn observe(
        &self,
        x: &[f64],
        y: &[f64],
        curves: impl IntoIterator<Item = Range<usize>>,
    ) -> (f64, f64) {
        let model = &*self.0;
        let means = model
            .parameters
            .polarity
            .order(model.statistics.means(x, y, curves));
        *model.means.lock().unwrap_or_else(PoisonError::into_inner) = Some(means);
        means
    }

    /// `(c_in, c_out)` of the region last observed (`None` before the first observation).
    pub fn means(&self) -> Option<(f64, f64)> {
        *self.0.means.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The image and its primitive.
    pub fn statistics(&self) -> &RegionStatistics {
        &self.0.statistics
    }

    /// The region's hook that observes it before every step, for
    /// [`crate::RegionStepper::with_before_step`].
    pub fn before_step(&self) -> BeforeStep {
        let force = self.clone();
        Box::new(move |_time, x, y, curves| {
            force.observe(x, y, node_ranges(curves));
            Ok(())
        })
    }
}

impl DrivingForce for ChanVeseForce {
    fn evaluate(
        &mut self,
        _t: f64,
        x: &[f64],
        y: &[f64],
        _nx: &[f64],
        _ny: &[f64],
        out: &mut [f64],
    ) -> std::result::Result<(), Cause> {
        // A curve's stepper evaluates its flow once when it is made, before the run has shown
        // the region; the run evaluates it again after (the core's renew_frame).
        let (c_in, c_out) = match self.means() {
            Some(means) => means,
            None => self.observe(x, y, std::iter::once(0..x.len())),
        };
        let model = &*self.0;
        let p = &model.parameters;
        let image = model.statistics.image();
        let contrast = (c_in - c_out).abs().max(model.min_contrast);
        let scale = contrast * contrast;
        for i in 0..x.len() {
            let (xc, yc) = image.clamp(x[i], y[i]);
            let value = image.sample(xc, yc).ok_or(Cause::OutsideField {
                node: i,
                x: x[i],
                y: y[i],
            })?;
            let region = p.lambda2 * (value - c_out).powi(2) - p.lambda1 * (value - c_in).powi(2);
            let mut f = p.speed * (region / scale).clamp(-1.0, 1.0);
            if (xc, yc) != (x[i], y[i]) {
                let share = ((x[i] - xc).hypot(y[i] - yc) / p.border).min(1.0);
                f += share * (-p.speed - f);
            }
            out[i] = f;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::iter::once;

    /// The ramp `I = x / 29` on 20 × 30 pixels: 0 on the left border, 1 on the right.
    fn ramp() -> RegionStatistics {
        let values: Vec<f64> = (0..20)
            .flat_map(|_| (0..30).map(|i| f64::from(i) / 29.0))
            .collect();
        RegionStatistics::new(20, 30, values).unwrap()
    }

    /// The rectangle `[x0, x1] × [y0, y1]`, counter-clockwise.
    fn rectangle(x0: f64, x1: f64, y0: f64, y1: f64) -> (Vec<f64>, Vec<f64>) {
        (vec![x0, x1, x1, x0], vec![y0, y0, y1, y1])
    }

    fn values(force: &mut ChanVeseForce, x: &[f64], y: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; x.len()];
        let normals = vec![0.0; x.len()];
        force
            .evaluate(0.0, x, y, &normals, &normals, &mut out)
            .unwrap();
        out
    }

    #[test]
    fn the_force_is_the_clipped_normalised_region_term_with_a_ramp_outside() {
        // The region x ∈ [20, 28] of the ramp: the means are exact (the primitive of a linear
        // row is read exactly along vertical edges): c_in = 24/29 and, outside, the mean of
        // x/29 over [0, 20] ∪ [28, 29], (20·10 + 1·28.5)/21/29.
        let parameters = ChanVeseParameters {
            lambda2: 0.5,
            ..ChanVeseParameters::new(2.0)
        };
        let mut force = ChanVeseForce::new(ramp(), parameters).unwrap();
        assert_eq!(force.means(), None);
        let (rx, ry) = rectangle(20.0, 28.0, 0.0, 19.0);
        let (c_in, c_out) = force.observe(&rx, &ry, once(0..4));
        assert!((c_in - 24.0 / 29.0).abs() < 1e-14, "{c_in}");
        assert!((c_out - 228.5 / 21.0 / 29.0).abs() < 1e-14, "{c_out}");
        assert_eq!(force.means(), Some((c_in, c_out)));
        let term = |v: f64| {
            let r = 0.5 * (v - c_out).powi(2) - (v - c_in).powi(2);
            2.0 * (r / (c_in - c_out).powi(2)).clamp(-1.0, 1.0)
        };
        // At the inside mean λ2 · speed = 1, at the outside mean −λ1 · speed = −2, between by
        // the formula; the left border, darker than the outside mean, is clipped to −speed.
        let x = [24.0, 228.5 / 21.0, 15.3, 0.0, 30.0, 31.0, 33.0, 40.0, 31.0];
        let y = [5.0, 7.0, 9.5, 3.0, 10.0, 10.0, 10.0, 10.0, 21.0];
        let f = values(&mut force, &x, &y);
        assert!((f[0] - 1.0).abs() < 1e-13, "{}", f[0]);
        assert!((f[1] + 2.0).abs() < 1e-13, "{}", f[1]);
        assert!((f[2] - term(15.3 / 29.0)).abs() < 1e-15);
        assert_eq!(f[3], -2.0);
        // Outside the image the force falls from the border's value (I = 1) to −speed over
        // 4 pixels: 1, 2 and 4 pixels out a quarter, a half and all the way, and beyond.
        let border = term(1.0);
        assert!(border > -2.0);
        for (k, share) in [(4, 0.25), (5, 0.5), (6, 1.0), (7, 1.0)] {
            assert!(
                (f[k] - (border + share * (-2.0 - border))).abs() < 1e-15,
                "{k}"
            );
        }
        // Beyond the corner (29, 19) by (2, 2): the distance to the image, 2√2.
        let share = 8f64.sqrt() / 4.0;
        assert!((f[8] - (border + share * (-2.0 - border))).abs() < 1e-15);
    }

    #[test]
    fn the_polarity_orders_the_means_and_a_first_evaluation_observes_its_own_curve() {
        // Measured round the dark left part, the inside mean is the smaller one.
        let (rx, ry) = rectangle(1.0, 9.0, 2.0, 17.0);
        let measured = ramp().means(&rx, &ry, once(0..4));
        assert!(measured.0 < measured.1);
        for (polarity, expected) in [
            (Polarity::Auto, measured),
            (Polarity::Dark, measured),
            (Polarity::Bright, (measured.1, measured.0)),
        ] {
            let parameters = ChanVeseParameters {
                polarity,
                ..ChanVeseParameters::new(1.0)
            };
            let mut force = ChanVeseForce::new(ramp(), parameters).unwrap();
            // Not shown a region yet: the curve it is evaluated on is the region.
            values(&mut force, &rx, &ry);
            assert_eq!(force.means(), Some(expected), "{polarity:?}");
            // A clone shares the means.
            let clone = force.clone();
            clone.observe(&[0.0, 29.0, 29.0], &[0.0, 0.0, 19.0], once(0..3));
            assert_ne!(force.means(), Some(expected));
        }
        assert_eq!(Polarity::from_name("bright").unwrap(), Polarity::Bright);
        let err = Polarity::from_name("light").unwrap_err();
        assert!(
            err.to_string().contains("unknown polarity \"light\""),
            "{err}"
        );
    }

    #[test]
    fn refuses_parameters_out_of_range() {
        for (parameters, message) in [
            (ChanVeseParameters::new(0.0), "speed = 0 is not allowed"),
            (
                ChanVeseParameters {
                    lambda1: -1.0,
                    ..ChanVeseParameters::new(1.0)
                },
                "lambda1 = -1 is not allowed",
            ),
            (
                ChanVeseParameters {
                    border: f64::NAN,
                    ..ChanVeseParameters::new(1.0)
                },
                "border = NaN is not allowed",
            ),
        ] {
            let err = ChanVeseForce::new(ramp(), parameters).unwrap_err();
            assert!(err.to_string().contains(message), "{err}");
        }
    }
}
