//! The paper's stated comparisons as data.

use serde::{Deserialize, Serialize};

use frta_sim::SimError;

/// One comparison the paper states (an entry of `data/paper-claims.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// Identifier, e.g. `S-C-LAL`.
    pub id: String,
    /// The condition it is about: "static", "dynamic", or "both" (for the dynamic vs static
    /// kinds). Named `scenario` in the data file, as in the paper.
    #[serde(rename = "scenario")]
    pub condition: String,
    /// The metric key (a [`frta_sim::Metrics`] field name).
    pub metric: String,
    /// The kind of comparison, with what it needs.
    #[serde(flatten)]
    pub kind: ClaimKind,
    /// The paper's wording.
    pub text: String,
    /// The instances the claim covers.
    pub instances: Vec<String>,
}

/// The kind of a claim and what it needs (`"kind"` in the data file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ClaimKind {
    /// FRTA differs from `vs` by `value` % (relative).
    Relative {
        /// The algorithm FRTA is compared with.
        vs: String,
        /// The stated relative difference, %.
        value: f64,
    },
    /// FRTA exceeds `vs` by at least `value` % (relative; 0 for "higher").
    RelativeAtLeast {
        /// The algorithm FRTA is compared with.
        vs: String,
        /// The stated least relative difference, %.
        value: f64,
    },
    /// The metric of each of `algorithms` (FRTA if empty) is `value`.
    Absolute {
        /// The algorithms concerned (FRTA if empty).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        algorithms: Vec<String>,
        /// The stated value.
        value: f64,
    },
    /// `algorithm` has the lowest mean.
    Lowest {
        /// The algorithm concerned.
        algorithm: String,
    },
    /// `algorithm` has the highest mean.
    Highest {
        /// The algorithm concerned.
        algorithm: String,
    },
    /// Messages / completed tasks is about `value` for each of `algorithms`.
    RatioToCompleted {
        /// The algorithms concerned.
        algorithms: Vec<String>,
        /// The stated ratio.
        value: f64,
    },
    /// Messages / robots is about `value` for each of `algorithms`.
    RatioToRobots {
        /// The algorithms concerned.
        algorithms: Vec<String>,
        /// The stated ratio.
        value: f64,
    },
    /// Each of `algorithms` takes longer than every one of `vs_all`.
    SlowerThan {
        /// The slower algorithms.
        algorithms: Vec<String>,
        /// The faster ones.
        vs_all: Vec<String>,
    },
    /// Each of `algorithms` has a lower mean in the dynamic condition than in the static one.
    DynamicBelowStatic {
        /// The algorithms concerned.
        algorithms: Vec<String>,
    },
    /// Each of `algorithms` has a higher mean in the dynamic condition than in the static one.
    DynamicAboveStatic {
        /// The algorithms concerned.
        algorithms: Vec<String>,
    },
}

#[derive(Deserialize)]
struct ClaimsFile {
    claims: Vec<Claim>,
}

/// The paper's stated comparisons, shipped with the crate (47 claims).
///
/// # Errors
/// [`SimError::Json`] if the bundled file is corrupt (a build defect; tested), naming the line
/// and column.
pub fn claims() -> Result<Vec<Claim>, SimError> {
    serde_json::from_str::<ClaimsFile>(include_str!("../../data/paper-claims.json"))
        .map(|f| f.claims)
        .map_err(|e| SimError::Json {
            name: "paper-claims.json".into(),
            line: e.line(),
            column: e.column(),
            reason: e.to_string(),
        })
}

/// The verdict on one claim in one instance (and for one algorithm, for claims about several).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// The claim's id.
    pub claim: String,
    /// The instance.
    pub instance: String,
    /// The algorithm concerned, for claims about several.
    pub algorithm: Option<String>,
    /// What the paper states (a figure, or a direction such as "lowest").
    pub stated: String,
    /// What was measured.
    pub measured: String,
    /// `Some(true)` reproduced, `Some(false)` not, `None` not run (cells missing).
    pub reproduced: Option<bool>,
}

/// A claim and its checks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClaimResult {
    /// The claim.
    pub claim: Claim,
    /// One check per instance (and algorithm).
    pub checks: Vec<Check>,
}

impl ClaimResult {
    /// Reproduced in every check that ran (`None` if none ran).
    #[must_use]
    pub fn reproduced(&self) -> Option<bool> {
        let ran: Vec<bool> = self.checks.iter().filter_map(|c| c.reproduced).collect();
        (!ran.is_empty()).then(|| ran.iter().all(|r| *r))
    }
}
