//! Batch runs in parallel (rayon). Each run is independent and deterministic (its own
//! controller copy, its own seeded sensor), so results equal sequential runs bit for bit.

use super::config::{Scenario, SimConfig};
use super::long_run::RunHooks;
use super::result::SimResult;
use super::runner::simulate_with;
use crate::controller::Controller;
use crate::dynamics::Plant;
use crate::error::Result;
use rayon::prelude::*;

/// One run of a batch; the controller is owned (moved to its worker thread).
#[derive(Clone, Debug)]
pub struct BatchCase<'a, C> {
    /// The plant.
    pub plant: &'a Plant,
    /// The controller (reset before the run).
    pub controller: C,
    /// The scenario.
    pub scenario: &'a Scenario,
    /// The configuration.
    pub config: &'a SimConfig,
}

/// Runs every case in parallel; the output is in the order of `cases`.
pub fn simulate_batch<C: Controller + Send>(
    cases: Vec<BatchCase<'_, C>>,
) -> Vec<Result<SimResult>> {
    simulate_batch_with(cases, &RunHooks::default())
}

/// [`simulate_batch`] with hooks shared by all runs: once `hooks.cancel` reads `true`,
/// running cases stop at their next look and cases not yet started return at once (empty
/// and `interrupted`); `hooks.progress` counts the control periods of all runs.
pub fn simulate_batch_with<C: Controller + Send>(
    cases: Vec<BatchCase<'_, C>>,
    hooks: &RunHooks<'_>,
) -> Vec<Result<SimResult>> {
    cases
        .into_par_iter()
        .map(|mut c| {
            if hooks
                .cancel
                .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
            {
                let mut r = SimResult::with_capacity(0);
                r.interrupted = true;
                r.final_state = c.scenario.initial;
                return Ok(r);
            }
            simulate_with(
                c.plant,
                &mut c.controller,
                c.scenario,
                c.config,
                hooks,
                None,
            )
        })
        .collect()
}

/// Runs every combination plants x scenarios x controllers with one `config`, in parallel.
/// Output order: plant-major, then scenario, then controller
/// (index = (ip * scenarios.len() + is) * controllers.len() + ic).
pub fn simulate_grid<C: Controller + Clone + Send>(
    plants: &[Plant],
    scenarios: &[Scenario],
    controllers: &[C],
    config: &SimConfig,
) -> Vec<Result<SimResult>> {
    let mut cases = Vec::with_capacity(plants.len() * scenarios.len() * controllers.len());
    for plant in plants {
        for scenario in scenarios {
            for c in controllers {
                cases.push(BatchCase {
                    plant,
                    controller: c.clone(),
                    scenario,
                    config,
                });
            }
        }
    }
    simulate_batch(cases)
}
