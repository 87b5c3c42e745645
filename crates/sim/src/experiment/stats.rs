//! One metric over a cell's runs: mean, standard deviation, 95 % confidence interval.

use serde::{Deserialize, Serialize};

/// Mean, standard deviation and 95 % confidence half-width of one metric over the runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n - 1); 0 for one run.
    pub sd: f64,
    /// Half-width of the 95 % confidence interval of the mean (Student's t).
    pub ci95: f64,
}

/// Two-sided 97.5 % quantiles of Student's t for 1 to 30 degrees of freedom.
const T975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

impl Stat {
    /// All zero.
    #[must_use]
    pub fn zero() -> Stat {
        Stat {
            mean: 0.0,
            sd: 0.0,
            ci95: 0.0,
        }
    }

    /// The statistics of `xs` (all zero for an empty slice), folded in order by
    /// [`Accumulator`].
    #[must_use]
    pub fn of(xs: &[f64]) -> Stat {
        let mut a = Accumulator::default();
        for &x in xs {
            a.add(x);
        }
        a.stat()
    }
}

/// Mean and variance of a stream of values, one at a time (Welford's algorithm), so that an
/// experiment's memory does not grow with its runs. The same values in the same order give
/// the same result, bit for bit.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Accumulator {
    n: u64,
    mean: f64,
    m2: f64,
}

impl Accumulator {
    /// Adds one value.
    pub fn add(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }

    /// Values added.
    #[must_use]
    pub fn count(&self) -> u64 {
        self.n
    }

    /// The statistics so far (all zero with no value; sd 0 with one).
    #[must_use]
    pub fn stat(&self) -> Stat {
        let n = self.n;
        if n < 2 {
            return Stat {
                mean: self.mean,
                sd: 0.0,
                ci95: 0.0,
            };
        }
        let sd = (self.m2.max(0.0) / (n - 1) as f64).sqrt();
        let t = usize::try_from(n - 2)
            .ok()
            .and_then(|k| T975.get(k).copied())
            .unwrap_or(1.96);
        Stat {
            mean: self.mean,
            sd,
            ci95: t * sd / (n as f64).sqrt(),
        }
    }
}
