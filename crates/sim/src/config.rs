//! The settings of a run beyond the scenario and the allocator.

use frta_alloc::CostModel;
use serde::{Deserialize, Serialize};

use crate::{FailureModel, SimError};

/// How a moving robot arrives at its task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Arrival {
    /// Land on the task when the remaining distance is at most one step (the default).
    #[default]
    Land,
    /// NetLogo compatibility: step a full step and arrive when `round(x) == task.x` and
    /// `round(y) == task.y` (round half up). Reproduces a defect of Schwarzrock et al.'s model:
    /// a robot that starts within about one step of its task can step past it for ever.
    NetLogo,
}

/// Settings of a run beyond the scenario and the allocator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// Random failures (the dynamic scenario); scheduled failures of the scenario always apply.
    pub failures: FailureModel,
    /// The arrival rule.
    pub arrival: Arrival,
    /// The cost model used for Algorithm 1's line 15 (who becomes unavailable); the paper's
    /// default, the same as the allocators'.
    pub cost: CostModel,
    /// Whether to measure the wall time spent in the allocator.
    pub measure_runtime: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            failures: FailureModel::None,
            arrival: Arrival::Land,
            cost: CostModel::default(),
            measure_runtime: true,
        }
    }
}

impl SimConfig {
    /// The paper's static scenario.
    #[must_use]
    pub fn static_scenario() -> Self {
        Self::default()
    }

    /// The paper's dynamic scenario: per-robot failures with `h = 150 000`.
    #[must_use]
    pub fn dynamic_scenario() -> Self {
        Self {
            failures: FailureModel::paper_dynamic(),
            ..Self::default()
        }
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for an invalid failure model.
    pub fn validate(&self) -> Result<(), SimError> {
        self.failures.validate()
    }
}
