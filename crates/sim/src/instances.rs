//! The paper's four instances, shipped inside the crate (spec §8; data as in the paper's
//! appendix, with their source in each file).

use crate::{Scenario, SimError};

impl Scenario {
    /// The paper's instance `n` (1 to 4), shipped inside the crate.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for another `n`; [`SimError::Invalid`] or
    /// [`SimError::Json`] if the shipped data were corrupt (a build defect).
    pub fn paper_instance(n: u32) -> Result<Self, SimError> {
        let text = match n {
            1 => include_str!("../data/instance1.json"),
            2 => include_str!("../data/instance2.json"),
            3 => include_str!("../data/instance3.json"),
            4 => include_str!("../data/instance4.json"),
            _ => {
                return Err(SimError::InvalidParameter {
                    name: "instance",
                    reason: format!("the paper has instances 1 to 4, not {n}"),
                });
            }
        };
        Self::from_json(text, &format!("instance{n}"))
    }
}
