//! Coordination beside the token: the protocols the field uses most, on the same worlds.
//!
//! The paper's robots coordinate by passing one token ([`Coordination::Token`], the default:
//! nothing here runs). [`SimConfig::coordination`](crate::SimConfig::coordination) chooses
//! another, run by the same [`World`](crate::World): the same robots, tasks, resources,
//! motion, failures, radio ([`crate::Comm`]), arrivals, deadlines and metrics; only the tick's
//! visit phase is replaced.
//!
//! * [`Coordination::Auction`]: a sequential single-item auction ([`auction`]) held by the
//!   base station (at the world's centre, a radio node reaching `base_range`).
//! * [`Coordination::Cbba`]: the consensus-based bundle algorithm ([`cbba`], its rounds in
//!   `consensus`) among the robots (each hearing those within `range`).
//! * [`Coordination::Assignment`]: a central planner at the base station that gives the
//!   robots it believes idle the one-task-each assignment of largest total value
//!   ([`hungarian`]), from the robots' reports.
//!
//! Each knows only what it hears: they reach the world through one narrow interface,
//! [`Field`], which has no claim book and no task states (see its notes).
//!
//! Every protocol values a task for a robot as the FRTA system values it, its capability `C`
//! on Eq. (9)'s normalised distance and affinity from where the robot's plan leaves it
//! ([`Valuation::Common`]; [`Valuation::Linear`] is SAL and LAL's linear capability instead),
//! and respects the resource constraint (Eq. 7). Every message (announcement, bid, award,
//! consensus broadcast) goes through the radio: range, loss with the token's acknowledgement
//! and retry rules for the messages sent to one receiver, and one loss draw per receiver for a
//! broadcast (the protocols' own random stream, [`crate::rng::Stream::Market`]); each is
//! counted in the report's `messages`, and with
//! [`SimConfig::count_bytes`](crate::SimConfig::count_bytes) its size in `bytes`: the size of
//! its frame in the project's wire format (`frta_token::wire`, authenticated), as the token's
//! are. A round completes within its tick, so a market protocol takes no radio latency (a
//! configuration with one is refused); a message that needs retries arrives as
//! [`crate::Comm`]'s one rule says, `ack_timeout` ticks later per retry, for every protocol.
//! With [`SimConfig::claims_per_tick`](crate::SimConfig::claims_per_tick), every protocol
//! claims at most that many tasks a tick. CPU time (`runtime_ms`) covers decisions only:
//! choosing, bidding, consensus, solving; encoding messages for the byte count is outside it,
//! as it is for the token.

pub mod auction;
pub(crate) mod book;
pub mod cbba;
pub(crate) mod consensus;
pub mod field;
pub mod hungarian;
pub(crate) mod planner;
pub mod value;

pub use crate::coordination::{Coordination, MAX_BUNDLE, MAX_ROUNDS_PER_TICK, Valuation};
pub use field::{Field, Node, Seen, Taken};

use crate::SimError;
use frta_alloc::{Chain, Pick, RobotView, Selection};
use value::{OpenTasks, Valuer};

/// The picks of `picks` (positions into `open`) along `robot`'s chain: each cost the cost
/// model's from where the one before leaves it, each capability the valuation's (its reward
/// under the own-capability reading).
pub(crate) fn chain(
    valuer: &Valuer,
    open: &OpenTasks,
    robot: &RobotView<'_>,
    picks: &[usize],
) -> Result<Selection, SimError> {
    let mut selection = Selection::new();
    let mut chain = Chain::of(robot);
    for (k, &p) in picks.iter().enumerate() {
        let t = &open.views()[p];
        let eq9 = open.normalised(valuer.cost(), robot, (chain.at, chain.busy), &picks[..k]);
        let capability = valuer.value(open, robot, &eq9, p)?;
        let cost = chain.cost(valuer.cost(), robot, t);
        selection.picks.push(Pick {
            task: t.id,
            capability,
            cost,
        });
        chain = chain.then(t, cost);
    }
    Ok(selection)
}
