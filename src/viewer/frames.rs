//! The viewer's states: positions at a bounded number of instants, of at most a bounded number
//! of robots (one in every `stride` beyond it), each coordinate quantized to 16 bits against the
//! scene's extent and packed little-endian, frame by frame, robot by robot, axis by axis.

use crate::sim::Sample;

/// The most robots a viewer draws; of a larger swarm, one in every `stride`.
pub const DRAWN_MAX: usize = 20_000;
/// The most positions (robot × frame) a viewer holds: 1.5·10⁶ points are 6 MB in 2-D (8 MB
/// as base64), so that the page stays under 10 MB at 10⁴ robots.
pub const POSITIONS_MAX: usize = 1_500_000;
/// Levels of a quantized coordinate.
const LEVELS: f64 = 65535.0;

/// Quantized states of the drawn robots.
#[derive(Debug, Clone, PartialEq)]
pub struct Frames {
    /// Dimension `d`.
    pub dim: usize,
    /// Robots of the run.
    pub robots: usize,
    /// One robot in every `stride` is drawn (robots `0, stride, 2·stride, …`).
    pub stride: usize,
    /// The frames' times, s.
    pub times: Vec<f64>,
    /// Each frame's index in the samples it was made from.
    pub samples: Vec<usize>,
    /// The lower corner of the extent, per axis.
    pub min: Vec<f64>,
    /// The extent's side per axis (at least 1e-9 m).
    pub span: Vec<f64>,
    /// `times.len() × drawn × dim` levels.
    pub levels: Vec<u16>,
}

impl Frames {
    /// The frames of `samples` (states of `robots` robots in `R^dim`, in time order), at most
    /// [`POSITIONS_MAX`] positions of at most [`DRAWN_MAX`] robots; the first and last states
    /// are always kept. `extra` points (goals, obstacles) widen the extent.
    pub fn new(samples: &[Sample], dim: usize, robots: usize, extra: &[Vec<f64>]) -> Self {
        let stride = robots.div_ceil(DRAWN_MAX).max(1);
        let drawn = robots.div_ceil(stride);
        let budget = (POSITIONS_MAX / drawn.max(1)).max(2);
        let every = samples.len().div_ceil(budget).max(1);
        let mut kept: Vec<usize> = (0..samples.len()).step_by(every).collect();
        if samples.len() > 1 && kept.last() != Some(&(samples.len() - 1)) {
            kept.push(samples.len() - 1);
        }
        let (mut lo, mut hi) = (vec![f64::INFINITY; dim], vec![f64::NEG_INFINITY; dim]);
        let mut widen = |p: &[f64]| {
            for a in 0..dim {
                if p[a].is_finite() {
                    lo[a] = lo[a].min(p[a]);
                    hi[a] = hi[a].max(p[a]);
                }
            }
        };
        for &k in &kept {
            for r in (0..robots).step_by(stride) {
                widen(&samples[k].q.as_slice()[r * dim..(r + 1) * dim]);
            }
        }
        extra.iter().for_each(|p| widen(p));
        let min: Vec<f64> = lo.iter().map(|&l| if l.is_finite() { l } else { 0.0 }).collect();
        let span: Vec<f64> = (0..dim).map(|a| if hi[a] > lo[a] { hi[a] - lo[a] } else { 0.0 }.max(1e-9)).collect();
        let mut levels = Vec::with_capacity(kept.len() * drawn * dim);
        for &k in &kept {
            for r in (0..robots).step_by(stride) {
                for a in 0..dim {
                    let u = (samples[k].q[r * dim + a] - min[a]) / span[a];
                    levels.push((u.clamp(0.0, 1.0) * LEVELS).round() as u16);
                }
            }
        }
        Self {
            dim,
            robots,
            stride,
            times: kept.iter().map(|&k| samples[k].t).collect(),
            samples: kept,
            min,
            span,
            levels,
        }
    }

    /// Robots drawn.
    pub fn drawn(&self) -> usize {
        self.robots.div_ceil(self.stride)
    }

    /// The largest error of a decoded coordinate on axis `a`: half a level.
    pub fn quantum(&self, a: usize) -> f64 {
        0.5 * self.span[a] / LEVELS
    }

    /// Drawn robot `k`'s (robot `k·stride`'s) decoded position in frame `f`.
    pub fn position(&self, f: usize, k: usize) -> Vec<f64> {
        let at = (f * self.drawn() + k) * self.dim;
        (0..self.dim).map(|a| self.min[a] + self.levels[at + a] as f64 / LEVELS * self.span[a]).collect()
    }

    /// The levels as little-endian bytes.
    pub fn bytes(&self) -> Vec<u8> {
        self.levels.iter().flat_map(|l| l.to_le_bytes()).collect()
    }
}
