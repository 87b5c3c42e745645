//! The limits every reader and builder checks before it allocates or loops, so that no input
//! (a file, a definition built in code, a deserialised value) can exhaust memory, overflow the
//! stack or make an evaluation run for ever. Each is far above what a real engine needs.

/// The deepest nesting of a rule antecedent (parentheses, or `Expr::And` / `Expr::Or` inside
/// one another). The rule parser, [`crate::EngineBuilder::build`] and the FLL and FIS readers
/// refuse deeper ones; deeper trees built in code are still dropped and displayed safely.
pub const MAX_RULE_DEPTH: usize = 64;

/// The most knots per smooth output term ([`crate::EngineBuilder::smooth_knots`]).
pub const MAX_SMOOTH_KNOTS: usize = 1 << 16;

/// The largest resolution of a sampled defuzzifier: every evaluation walks this many points.
pub const MAX_RESOLUTION: usize = 1_000_000;

/// The most input or output variables an FLL or FIS file may declare (a FIS section number
/// such as `[Input100000000]` is refused before anything is allocated).
pub const MAX_VARIABLES: usize = 1_024;

/// The most terms of one variable in a FIS file (`NumMFs`, `MF12=`).
pub const MAX_TERMS: usize = 4_096;

/// The largest magnitude of a variable's bounds and of a term's parameters. Beyond it, the
/// defuzzifiers' sums of squares would overflow to infinity and read as "no rule fired".
pub const MAX_MAGNITUDE: f64 = 1e150;

/// The longest text (a rule, a token, a value) an error message quotes whole; longer text is
/// cut with an ellipsis, so that a message stays one readable line.
pub const MAX_QUOTED_CHARS: usize = 80;

/// The most coefficients a `Linear` term may have: one per input (at most
/// [`MAX_VARIABLES`]) and the constant.
pub const MAX_LINEAR_COEFFICIENTS: usize = MAX_VARIABLES + 1;

/// The most points a `Discrete` term may have.
pub const MAX_DISCRETE_POINTS: usize = 1 << 16;

/// The longest formula a `Function` term may have, in characters.
pub const MAX_FUNCTION_CHARS: usize = 4_096;

/// The most operands a `Function` formula may hold pending at once (its evaluation stack,
/// which lives on the call stack, so that evaluation never allocates).
pub const MAX_FUNCTION_STACK: usize = 32;
