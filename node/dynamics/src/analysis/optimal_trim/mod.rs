//! Optimal trim of over-actuated aircraft (paper section 6): among all trims, the one that
//! minimises a criterion (total power, maximum rotor thrust, maximum rotor torque, or a
//! weighted sum), within the effector and attitude limits, with the trim residual held
//! within a tolerance p.
//!
//! # The paper's method ([`Method::Kernel`])
//! Near a trim the dynamics are linear, ẋ ≈ A·x + B·u (paper eq. 2), so every change of
//! the unknowns inside the kernel of the trim Jacobian J = ∂F/∂z (the control matrix B
//! extended by the attitude columns) keeps the accelerations zero to first order: the
//! search runs in that kernel, inside a "tube" |F| ≤ p. Each iteration:
//! 1. J and the criterion gradient g by central differences (one-sided at a limit); a
//!    column that moves only a few elements (a rotor speed, a control surface) recomputes
//!    only their wrenches, exactly as a whole evaluation would (`space.rs`, `partial`);
//! 2. the active limits join J as equality rows, and a limit whose multiplier has the
//!    wrong sign is released; the steepest descent direction is −P·g, P the projector on
//!    the kernel of [J; active limits]. When every active limit bounds one unknown (the
//!    all-effectors space), that kernel is the kernel of J restricted to the free unknowns,
//!    and one thin SVD of that 7 × |free| block gives P, the multipliers and the
//!    corrections below (`Split`); other spaces (mixers) take the general SVDs;
//! 3. a line search along it (expansion by doubling, dichotomy by thirds, then one
//!    quadratic interpolation), first trial at twice the previous iteration's accepted
//!    step (at most h), each trial point brought back into the tube by chord Newton
//!    corrections with the iteration's J;
//! 4. when the gradient step gives nothing, the exploratory directions: ± every kernel
//!    basis vector at the current step size, the best one followed by a line search;
//! 5. when neither improves, the step size shrinks; at its floor the next "funnel" stage
//!    starts with a smaller p (and, for the max criteria, a sharper smooth maximum).
//!
//! After the multi-start, the power search restarts from the best optimum with its step
//! sizes reset while that gains (a search that stalled in the flat landscape descends
//! again), and the reference SQP, started there, polishes it for every criterion: power
//! trims on the 17-effector Lift+Cruise reach optima 0.1–0.2 % lower at 30–38 m/s and
//! 0.7 % at 68 m/s, and no longer end above the SQP's own optimum (they did by 1.7e-4 at
//! 60 m/s once the local differences changed the round-off: the search is sensitive to it).
//!
//! The max criteria are not differentiable where two rotors share the maximum: the
//! gradient stages use the p-norm (Σ cᵢᵏ)^(1/k), which tends to the maximum as k grows
//! (k = 8, then 32; (Σ cᵢᵏ)^(1/k) exceeds max cᵢ by at most n^(1/k) − 1, 8 % for 12 rotors
//! at k = 32). The reported value is the exact maximum. The funnel's last stage for them is
//! the reference SQP's exact epigraph form, started at the best kernel optimum (with
//! second-order corrections): the smooth maximum's minimiser lies within ~ln(n)/k of the
//! minimax one. Sharper smoothing (k = 128, 512, as before) left mirror-image failure cases
//! of a symmetric aircraft up to 4e-4 apart after 600 iterations; the SQP converges onto the
//! minimax point in 5-15 iterations, to the same optimum from k = 32 as from k = 512 (the 12
//! OEI cases of the Lift+Cruise to 7 digits) with a third of the evaluations.
//!
//! Multi-start (the paper's "optional number of multi-starts"): the minimum-norm trim of
//! [`crate::trim`], the trims of the file's mixer strategies (hover, airplane, both) that
//! this search space can represent, and trims nearest random references. The best local
//! optimum wins. Because every start is a trim of the space and the search only accepts
//! improvements, the result is never worse than any of them. The starts run best first,
//! duplicates once (within 1e-6 in every scaled unknown, the trims' own convergence: in
//! hover every strategy finds the same trim), and a start that is
//! more than 10 % above the best optimum so far and closing the gap too slowly to catch up
//! is abandoned (`PRUNE_*`: on the 17-effector Lift+Cruise the hover-mixer start in
//! cruise took half of all evaluations to reach a local optimum 50 % above the best).
//!
//! # Reference optimiser ([`Method::Sqp`])
//! A general SQP (`analysis/sqp.rs`) whose quadratic subproblems are solved by the
//! Clarabel interior-point solver: the max criteria become the smooth epigraph problem
//! min s s.t. cᵢ(z) ≤ s, so it needs no smoothing.
//!
//! # The files
//! `options.rs` (what to optimise, how, and the result), `criteria.rs` (the criterion as
//! weighted terms of maxima), `local.rs` (the evaluation state of a local search: f, its
//! finite differences, the Newton restoration; the problem the SQP solves), `kernel.rs`
//! (the kernel search), `solve.rs` (the starts and the driver), `strategies.rs` (the fixed
//! trim strategies), `comparison.rs` (the strategies beside the optimum, Figure 15).

mod comparison;
mod criteria;
mod kernel;
mod local;
mod options;
mod solve;
mod strategies;

pub use comparison::{compare_strategies, power_curves, ComparisonReport, NoOptimum, OptimumReport, StrategyComparison};
pub use criteria::Criterion;
pub use options::{Method, OptimalTrim, OptimalTrimError, OptimalTrimOptions};
pub use solve::{optimal_trim, optimal_trim_from};
pub use strategies::{fixed_strategies, strategy_trims, OptimalReport, Strategy, StrategyTrim};
