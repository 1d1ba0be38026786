//! The robot's control period under the adaptive integrator (as the single joint's
//! `sim::adaptive_joint`): inputs held, steps landing on the next tick and on every
//! joint's disturbance edges, end-stop and wall contacts located as events.

use super::data::RobotData;
use super::dynamics::{derivative, joint_state};
use super::model::Robot;
use super::sim::{check_bounds, set_disturbance, stop_mask, RobotScenario};
use crate::error::Result;
use crate::sim::adaptive::{Dopri5, System};
use crate::sim::SimConfig;

/// The robot's stacked right-hand side with the inputs in `data` held.
pub(crate) struct RobotSystem<'a> {
    pub robot: &'a Robot,
    pub data: &'a mut RobotData,
    pub scenario: &'a RobotScenario,
    pub config: &'a SimConfig,
    /// End-stop mask at the last accepted step, and the entries counted.
    pub in_stop: u64,
    pub end_stop_hits: u32,
    walls: bool,
}

impl<'a> RobotSystem<'a> {
    pub fn new(
        robot: &'a Robot,
        data: &'a mut RobotData,
        scenario: &'a RobotScenario,
        config: &'a SimConfig,
        in_stop: u64,
    ) -> Self {
        let walls = scenario
            .disturbances
            .iter()
            .any(|d| d.wall_penetration(0.0).is_some());
        Self {
            robot,
            data,
            scenario,
            config,
            in_stop,
            end_stop_hits: 0,
            walls,
        }
    }
}

impl System for RobotSystem<'_> {
    fn rhs(&mut self, t: f64, y: &[f64], out: &mut [f64]) -> Result<()> {
        set_disturbance(self.data, self.scenario, t, y, self.robot.n());
        derivative(self.robot, self.data, y, out)
    }

    fn n_events(&self) -> usize {
        let n = self.robot.n();
        (if self.walls { 2 * n } else { n }).min(64)
    }

    fn event(&mut self, i: usize, y: &[f64]) -> f64 {
        let n = self.robot.n();
        if i < n {
            self.robot.transmissions()[i].end_stop_penetration(&joint_state(y, n, i))
        } else {
            let j = i - n;
            self.scenario.disturbances[j]
                .wall_penetration(y[n + j])
                .unwrap_or(-1.0)
        }
    }

    fn accepted(&mut self, t: f64, y: &[f64]) -> Result<()> {
        let n = self.robot.n();
        if let Some(e) = check_bounds(&y[..6 * n], n, self.config, t) {
            return Err(e);
        }
        let mask = stop_mask(self.robot, y);
        self.end_stop_hits += (mask & !self.in_stop).count_ones();
        self.in_stop = mask;
        Ok(())
    }
}

/// The earliest disturbance edge of any joint in (t, t_end), if any.
fn next_edge(scenario: &RobotScenario, t: f64, t_end: f64) -> Option<f64> {
    let mut best: Option<f64> = None;
    for d in &scenario.disturbances {
        for e in d.edges() {
            if e > t && e < t_end && !matches!(best, Some(b) if b <= e) {
                best = Some(e);
            }
        }
    }
    best
}

/// Integrates `y` from `t` to the next tick `t_next` with the inputs in `sys.data` held;
/// `dopri`'s first stage is the tick's derivative (`d_tick`).
pub(crate) fn advance_period(
    sys: &mut RobotSystem<'_>,
    dopri: &mut Dopri5<Vec<f64>>,
    t: f64,
    t_next: f64,
    y: &mut Vec<f64>,
    d_tick: &[f64],
) -> Result<()> {
    dopri.set_derivative(d_tick);
    let mut tc = t;
    while let Some(e) = next_edge(sys.scenario, tc, t_next) {
        dopri.advance(sys, &mut tc, e, y)?;
        dopri.invalidate();
    }
    dopri.advance(sys, &mut tc, t_next, y)
}
