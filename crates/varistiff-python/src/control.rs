//! Python wrappers of the gain scheduler (14) and the linearisation (8)-(10).
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::control::{
    sampled_damping, GainBounds, GainScheduler, LinearPlant, PoleTargets, ScheduleOutput,
    INPUT_NAMES, OUTPUT_NAMES, STATE_NAMES,
};
use varistiff_core::Gains;

use crate::errors::IntoPy;

fn gains_from(v: [f64; 4]) -> Gains {
    Gains {
        kp: v[0],
        kd: v[1],
        kt: v[2],
        ks: v[3],
    }
}

/// Builds bounds from optional (kp, kd, kt, ks) minima/maxima (defaults: the core's).
pub fn bounds_from(min: Option<[f64; 4]>, max: Option<[f64; 4]>) -> PyResult<GainBounds> {
    let d = GainBounds::default();
    let lo = min.map(gains_from).unwrap_or(d.min());
    let hi = max.map(gains_from).unwrap_or(d.max());
    GainBounds::new(lo, hi).py()
}

/// Pole targets from optional damping ratios and frequency ratios.
pub fn targets_from(xi: Option<[f64; 2]>, ratios: Option<[f64; 2]>) -> PyResult<PoleTargets> {
    let d = PoleTargets::default();
    PoleTargets::new(xi.unwrap_or(d.xi()), ratios.unwrap_or(d.ratio())).py()
}

fn output_dict<'py>(py: Python<'py>, out: &ScheduleOutput) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let g = out.gains;
    d.set_item("kp", g.kp)?;
    d.set_item("kd", g.kd)?;
    d.set_item("kt", g.kt)?;
    d.set_item("ks", g.ks)?;
    d.set_item(
        "poles",
        out.poles.iter().map(|p| [p.re, p.im]).collect::<Vec<_>>(),
    )?;
    d.set_item("poles_valid", out.poles_valid)?;
    d.set_item("damping", out.damping.to_vec())?;
    d.set_item("cost", out.cost)?;
    d.set_item("bounds_active", out.bounds_active)?;
    d.set_item("stiffness_met", out.stiffness_met)?;
    d.set_item("mode", format!("{:?}", out.mode))?;
    Ok(d)
}

/// The gain scheduler of (14): bounds, damping targets and warm-start memory.
#[pyclass(name = "GainScheduler", module = "varistiff._core")]
pub struct PyGainScheduler {
    inner: GainScheduler,
}

#[pymethods]
impl PyGainScheduler {
    #[new]
    #[pyo3(signature = (gains_min=None, gains_max=None, xi=None, ratios=None, max_iter=40))]
    fn new(
        gains_min: Option<[f64; 4]>,
        gains_max: Option<[f64; 4]>,
        xi: Option<[f64; 2]>,
        ratios: Option<[f64; 2]>,
        max_iter: u32,
    ) -> PyResult<Self> {
        let inner = GainScheduler::new(
            bounds_from(gains_min, gains_max)?,
            targets_from(xi, ratios)?,
            max_iter,
        )
        .py()?;
        Ok(Self { inner })
    }

    /// One scheduling step for the plant (J_theta, J_q, k_phi, dg_dq, damping); with
    /// `k_tot` the total stiffness (15) is imposed.
    #[pyo3(signature = (j_theta, j_q, k_phi, dg_dq=0.0, damping=0.0, k_tot=None))]
    #[allow(clippy::too_many_arguments)]
    fn schedule<'py>(
        &mut self,
        py: Python<'py>,
        j_theta: f64,
        j_q: f64,
        k_phi: f64,
        dg_dq: f64,
        damping: f64,
        k_tot: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let plant = LinearPlant::with_damping(j_theta, j_q, k_phi, dg_dq, damping).py()?;
        let out = match k_tot {
            Some(k) => self.inner.schedule_with_stiffness(&plant, k).py()?,
            None => self.inner.schedule(&plant).py()?,
        };
        output_dict(py, &out)
    }

    /// Cost (14) of gains (kp, kd, kt, ks) on the plant.
    #[pyo3(signature = (gains, j_theta, j_q, k_phi, dg_dq=0.0, damping=0.0))]
    fn cost(
        &self,
        gains: [f64; 4],
        j_theta: f64,
        j_q: f64,
        k_phi: f64,
        dg_dq: f64,
        damping: f64,
    ) -> PyResult<f64> {
        let plant = LinearPlant::with_damping(j_theta, j_q, k_phi, dg_dq, damping).py()?;
        Ok(self.inner.cost(&plant, &gains_from(gains)))
    }

    /// Sets the warm start (kp, kd, kt, ks), clipped into the bounds.
    fn set_warm_start(&mut self, gains: [f64; 4]) {
        self.inner.set_warm_start(gains_from(gains));
    }

    /// Forgets the warm start.
    fn reset(&mut self) {
        self.inner.reset();
    }
}

/// The linearised plant (8)-(9) as (A, B, C, D) with state, input and output names.
#[pyfunction]
#[pyo3(signature = (j_theta, j_q, k_phi, dg_dq=0.0, damping=0.0))]
pub fn linearise<'py>(
    py: Python<'py>,
    j_theta: f64,
    j_q: f64,
    k_phi: f64,
    dg_dq: f64,
    damping: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let p = LinearPlant::with_damping(j_theta, j_q, k_phi, dg_dq, damping).py()?;
    let to_rows = |m: &dyn Fn(usize, usize) -> f64, r: usize, c: usize| -> Vec<Vec<f64>> {
        (0..r).map(|i| (0..c).map(|j| m(i, j)).collect()).collect()
    };
    let (a, b, c, dd) = (p.a(), p.b(), p.c(), p.d());
    let d = PyDict::new(py);
    d.set_item(
        "A",
        PyArray2::from_vec2(py, &to_rows(&|i, j| a[(i, j)], 4, 4))?,
    )?;
    d.set_item(
        "B",
        PyArray2::from_vec2(py, &to_rows(&|i, j| b[(i, j)], 4, 2))?,
    )?;
    d.set_item(
        "C",
        PyArray2::from_vec2(py, &to_rows(&|i, j| c[(i, j)], 3, 4))?,
    )?;
    d.set_item(
        "D",
        PyArray2::from_vec2(py, &to_rows(&|i, j| dd[(i, j)], 3, 2))?,
    )?;
    d.set_item("states", STATE_NAMES.to_vec())?;
    d.set_item("inputs", INPUT_NAMES.to_vec())?;
    d.set_item("outputs", OUTPUT_NAMES.to_vec())?;
    Ok(d)
}

/// The smallest damping ratio of the joint's loop (8)-(9), sampled every `control_dt` s
/// with the torque held, over the operating points i given by the stiffness `k_phi[i]`,
/// the gravity stiffness `dg_dq[i]` and the gains `kp[i] kd[i] kt[i] ks[i]` of (12) (all
/// the same length); points where no finite loop exists (k_phi <= 0, non-finite gains)
/// are skipped. None when none is left. Errors: a bad `control_dt` or inertia.
#[pyfunction]
#[pyo3(signature = (j_theta, j_q, k_phi, dg_dq, kp, kd, kt, ks, control_dt, damping=0.0))]
#[allow(clippy::too_many_arguments)]
pub fn min_sampled_damping(
    j_theta: f64,
    j_q: f64,
    k_phi: Vec<f64>,
    dg_dq: Vec<f64>,
    kp: Vec<f64>,
    kd: Vec<f64>,
    kt: Vec<f64>,
    ks: Vec<f64>,
    control_dt: f64,
    damping: f64,
) -> PyResult<Option<f64>> {
    LinearPlant::with_damping(j_theta, j_q, 1.0, 0.0, damping).py()?;
    if !(control_dt > 0.0 && control_dt.is_finite()) {
        return Err(varistiff_core::VsaError::OutOfRange {
            name: "control_dt",
            value: control_dt,
            min: 0.0,
            max: f64::INFINITY,
        })
        .py();
    }
    let n = k_phi.len();
    if [dg_dq.len(), kp.len(), kd.len(), kt.len(), ks.len()]
        .iter()
        .any(|&l| l != n)
    {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "k_phi, dg_dq, kp, kd, kt, ks must have the same length",
        ));
    }
    let mut worst: Option<f64> = None;
    for i in 0..n {
        let Ok(plant) = LinearPlant::with_damping(j_theta, j_q, k_phi[i], dg_dq[i], damping) else {
            continue;
        };
        let g = Gains {
            kp: kp[i],
            kd: kd[i],
            kt: kt[i],
            ks: ks[i],
        };
        if let Ok(xi) = sampled_damping(&plant, &g, control_dt) {
            worst = Some(worst.map_or(xi, |w: f64| w.min(xi)));
        }
    }
    Ok(worst)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyGainScheduler>()?;
    m.add_function(wrap_pyfunction!(linearise, m)?)?;
    m.add_function(wrap_pyfunction!(min_sampled_damping, m)?)?;
    m.add(
        "MIN_SAMPLED_DAMPING",
        varistiff_core::control::MIN_SAMPLED_DAMPING,
    )?;
    Ok(())
}
