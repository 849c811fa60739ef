//! The [`Expert`] trait: gas readings in, a local goal g(t) in the `map` frame out (Sec. IV-A).

use nalgebra::Point2;

use crate::error::Result;
use crate::observation::GasObservation;

/// A local-goal expert (the paper's "expert algorithm", Sec. IV-A).
///
/// The caller (e.g. the task environment) asks for a new goal when the current one is reached
/// (within L_g) or, at the latest, after [`max_steps_per_goal`](Expert::max_steps_per_goal) control
/// steps. Experts keep memory between proposals (C(t-1), best reading so far, run direction, ...);
/// [`reset`](Expert::reset) clears it and reseeds the expert's own random generator, so the same
/// seed and the same observations give bit-identical goals.
///
/// The trait is dyn-compatible: `Box<dyn Expert + Send>` is what
/// [`ExpertConfig::build`](crate::ExpertConfig::build) returns.
pub trait Expert {
    /// Short name for logs and tables, e.g. `"gfoa"`.
    fn name(&self) -> &'static str;

    /// Starts a new episode: forgets all memory and reseeds the random generator with `seed`.
    fn reset(&mut self, seed: u64);

    /// Proposes the next local goal g(t), `map` frame, m.
    ///
    /// The goal is always finite and, when `observation.search_area` is set, inside it.
    ///
    /// # Errors
    /// Any [`ExpertError`](crate::ExpertError) describing why the observation cannot be used:
    /// non-finite or negative readings, too few ring samples, missing wind for wind-based
    /// experts, a missing true source for the oracle. A failed call leaves the memory unchanged.
    fn propose(&mut self, observation: &GasObservation<'_>) -> Result<Point2<f64>>;

    /// Schedule hint: the most control steps the caller should spend on one goal before asking
    /// again, or `None` when only reaching the goal should trigger a new one.
    fn max_steps_per_goal(&self) -> Option<u32> {
        None
    }
}
