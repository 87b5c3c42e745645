//! Random worlds drawn from the paper's instances: instance 3 with another 50 of the source's
//! 100 robots (the sensitivity study's Q3), and worlds of any size with instance 4's mix and
//! density (the scaling study).
//!
//! ```
//! use frta_lab::study::worlds;
//! let world = worlds::like_instance_4(200, 1_000, 1_000, 500.0 / (750.0 * 750.0), 7)?;
//! assert_eq!((world.robots.len(), world.tasks.len()), (200, 1_000));
//! assert_eq!(world, worlds::like_instance_4(200, 1_000, 1_000, 500.0 / (750.0 * 750.0), 7)?);
//! # Ok::<(), frta_sim::SimError>(())
//! ```

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

use frta_sim::{RobotSpec, Scenario, SimError, TaskSpec, WorldSize};

/// Instance 3 with a seeded random 50 of instance 4's 100 robots (the source's 100-robot
/// list; the paper's instance 3 takes its first 50), seed 3, in list order.
///
/// # Errors
/// [`SimError::Invalid`] if the shipped instances fail to load (a defect).
pub fn instance3_random_robots() -> Result<Scenario, SimError> {
    let mut s = Scenario::paper_instance(3)?;
    let all: Vec<RobotSpec> = Scenario::paper_instance(4)?.robots;
    let mut idx: Vec<usize> = (0..all.len()).collect();
    let mut state = 3u64;
    for k in 0..50.min(idx.len()) {
        state = frta_rng::splitmix64(state);
        let j = k + frta_rng::index_from_bits(state, (idx.len() - k) as u64) as usize;
        idx.swap(k, j);
    }
    let mut chosen: Vec<usize> = idx[..50.min(idx.len())].to_vec();
    chosen.sort_unstable();
    s.robots = chosen.into_iter().map(|k| all[k].clone()).collect();
    s.validate()?;
    Ok(s)
}

/// A random scenario like instance 4: `robots` robots and `tasks` tasks whose AS combinations
/// and target types (with their execution ticks and stimuli) are sampled from instance 4's,
/// at positions uniform in a square world of `density` tasks per square pixel, for a mission
/// of `ticks` ticks; every draw from a stream seeded with `seed`.
///
/// # Errors
/// [`SimError::InvalidParameter`] for a density that is not finite and > 0;
/// [`SimError::Invalid`] for a world the model refuses (no robot, a mission too long).
pub fn like_instance_4(
    robots: u32,
    tasks: u32,
    ticks: u32,
    density: f64,
    seed: u64,
) -> Result<Scenario, SimError> {
    if !(density.is_finite() && density > 0.0) {
        return Err(SimError::InvalidParameter {
            name: "density",
            reason: format!("must be finite and > 0, got {density}"),
        });
    }
    let base = Scenario::paper_instance(4)?;
    let side = (f64::from(tasks) / density).sqrt().round().max(1.0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut pick = |n: usize| frta_rng::uniform_index(n, &mut rng);
    let coord = |drawn: usize| (drawn as f64 / 1e6 * side).round();
    let robots = (0..robots)
        .map(|k| {
            let like = &base.robots[pick(base.robots.len())];
            RobotSpec {
                id: k,
                as_combinations: like.as_combinations.clone(),
                x: coord(pick(1_000_001)),
                y: coord(pick(1_000_001)),
                speed: None,
                fail_at: None,
            }
        })
        .collect();
    let tasks = (0..tasks)
        .map(|k| {
            let like = &base.tasks[pick(base.tasks.len())];
            TaskSpec {
                id: k,
                target_type: like.target_type,
                x: coord(pick(1_000_001)),
                y: coord(pick(1_000_001)),
                execution_ticks: like.execution_ticks,
                stimulus: like.stimulus,
                arrival_tick: None,
                deadline_tick: None,
            }
        })
        .collect();
    let s = Scenario {
        name: format!("random-{}x{}", base.robots.len(), base.tasks.len()),
        description: Some("random scenario with instance 4's mix and density".into()),
        source: None,
        world: WorldSize {
            width: side,
            height: side,
        },
        mission_ticks: ticks,
        affinity: base.affinity,
        robots,
        tasks,
        base_station: None,
    };
    s.validate()?;
    Ok(s)
}

/// The least-squares slope of `log y` on `log x` over `points` (`y` floored at 1e-6): the
/// exponent `k` of a power law `y ~ x^k`; `None` for fewer than two distinct `x`.
///
/// ```
/// let cubic: Vec<(f64, f64)> = (1..6).map(|x| (f64::from(x), f64::from(x).powi(3))).collect();
/// let k = frta_lab::study::worlds::scaling_exponent(&cubic).unwrap();
/// assert!((k - 3.0).abs() < 1e-9);
/// assert_eq!(frta_lab::study::worlds::scaling_exponent(&[(2.0, 1.0)]), None);
/// ```
#[must_use]
pub fn scaling_exponent(points: &[(f64, f64)]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .map(|p| (p.0.ln(), p.1.max(1e-6).ln()))
        .collect();
    let k = pts.len() as f64;
    let (sx, sy) = pts
        .iter()
        .fold((0.0, 0.0), |acc, p| (acc.0 + p.0, acc.1 + p.1));
    let (mx, my) = (sx / k, sy / k);
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    (pts.len() >= 2 && sxx > 0.0)
        .then(|| pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / sxx)
}
