//! N plants (joints or robots, each with its own parameters if wanted) stepped in one
//! call on all cores (rayon) with the GIL released, reading an `(N, n)` array of commands
//! and writing the states into preallocated arrays: no Python loop over the copies.
use numpy::{PyReadonlyArray2, PyReadwriteArray1, PyReadwriteArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use varistiff_core::robot::{Robot, RobotStepper};
use varistiff_core::sim::JointStepper;

use crate::errors::{parameter_error, IntoPy};
use crate::joint::PyJoint;
use crate::plant::{prepare, state_of, steps_of};
use crate::robot_plant::{build, initial, RobotPlantArgs};

/// One copy: a joint or a robot (its own model: per-copy parameters).
enum Member {
    Joint(Box<JointStepper>),
    Robot(Box<(Robot, RobotStepper)>),
}

/// Physics steps (over all copies) below which one call is stepped on the calling thread.
const SERIAL_WORK: usize = 2_000;

/// Status codes of a copy.
const OK: u8 = 0;
const DIVERGED: u8 = 1;
const BAD_INPUT: u8 = 2;

impl Member {
    fn physics_dt(&self) -> f64 {
        match self {
            Member::Joint(j) => j.physics_dt(),
            Member::Robot(r) => r.1.config().physics_dt,
        }
    }

    /// Advances `steps` physics steps under the held inputs.
    fn advance(&mut self, tau: &[f64], sd: &[f64], duration: f64) -> varistiff_core::Result<()> {
        match self {
            Member::Joint(j) => j.advance(tau[0], sd[0], duration),
            Member::Robot(r) => {
                let (robot, s) = &mut **r;
                s.advance(robot, tau, sd, duration)
            }
        }
    }

    /// The error `err` its last advance returned, with the state it stopped at.
    fn failure(&self, err: &varistiff_core::VsaError) -> String {
        match self {
            Member::Joint(j) => j.failure(err).to_string(),
            Member::Robot(r) => r.1.failure(err).to_string(),
        }
    }

    /// Writes the state blocks `[theta, q, sigma, dtheta, dq, dsigma]` (6 n values).
    fn write_state(&self, out: &mut [f64]) {
        match self {
            Member::Joint(j) => out.copy_from_slice(&j.state().to_array()),
            Member::Robot(r) => out.copy_from_slice(&r.1.state()[..out.len()]),
        }
    }

    /// Writes the measurement blocks `[theta, q, sigma, dtheta, dq]` (5 n values).
    fn write_measurement(&mut self, n: usize, out: &mut [f64]) {
        match self {
            Member::Joint(j) => {
                let m = j.measure();
                out.copy_from_slice(&[m.theta, m.q, m.sigma, m.dtheta, m.dq]);
            }
            Member::Robot(r) => {
                let m = r.1.measure(n);
                for (b, src) in [m.theta, m.q, m.sigma, m.dtheta, m.dq]
                    .into_iter()
                    .enumerate()
                {
                    out[b * n..(b + 1) * n].copy_from_slice(src);
                }
            }
        }
    }

    fn reset(&mut self, state: Option<&[f64]>, seed: Option<u64>) -> varistiff_core::Result<()> {
        match self {
            Member::Joint(j) => {
                let s = state.map(|s| state_of([s[0], s[1], s[2], s[3], s[4], s[5]]));
                j.reset(s, seed)
            }
            Member::Robot(r) => {
                let (robot, s) = &mut **r;
                s.reset(robot, state, seed)
            }
        }
    }
}

/// One copy's slots in a step: copy, status, error, (torques, set-points), (state row,
/// status out).
type Row<'a> = (
    (
        ((&'a mut Member, &'a mut u8), &'a mut Option<String>),
        (&'a [f64], &'a [f64]),
    ),
    (&'a mut [f64], &'a mut u8),
);

/// N plants stepped together.
#[pyclass(module = "varistiff._core", name = "VectorPlant")]
pub struct PyVectorPlant {
    copies: Vec<Member>,
    n: usize,
    status: Vec<u8>,
    errors: Vec<Option<String>>,
    pool: Option<rayon::ThreadPool>,
    threads: Option<usize>,
}

fn pool(threads: Option<usize>) -> PyResult<Option<rayon::ThreadPool>> {
    match threads {
        None => Ok(None),
        Some(0) => Err(parameter_error(
            "threads",
            "threads = 0 must be >= 1".into(),
        )),
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map(Some)
            .map_err(|e| parameter_error("threads", e.to_string())),
    }
}

impl PyVectorPlant {
    fn from_copies(copies: Vec<Member>, n: usize, threads: Option<usize>) -> PyResult<Self> {
        if copies.is_empty() {
            return Err(parameter_error(
                "n",
                "a vector plant needs >= 1 copy".into(),
            ));
        }
        let len = copies.len();
        Ok(Self {
            copies,
            n,
            status: vec![OK; len],
            errors: vec![None; len],
            pool: pool(threads)?,
            threads,
        })
    }

    /// `f` without the GIL, in the pool (all cores, or the `threads` asked for).
    fn run<R: Send>(&self, py: Python<'_>, f: impl FnOnce() -> R + Send) -> R {
        py.allow_threads(|| match &self.pool {
            Some(p) => p.install(f),
            None => f(),
        })
    }

    /// True when the copies are stepped on the calling thread: one thread asked for, or
    /// too little work to pay for the hand-over to the pool's threads.
    fn serial(&self, steps: usize) -> bool {
        self.threads == Some(1) || self.copies.len().saturating_mul(steps) < SERIAL_WORK
    }

    fn shape(&self, name: &str, got: &[usize], cols: usize) -> PyResult<()> {
        if got != [self.copies.len(), cols] {
            return Err(parameter_error(
                name,
                format!(
                    "{name} has shape {got:?}: expected ({}, {cols})",
                    self.copies.len()
                ),
            ));
        }
        Ok(())
    }
}

#[pymethods]
impl PyVectorPlant {
    /// N joint plants, copy i of `joints[i]` with the spec dict `specs[i]` (as
    /// `JointPlant`'s); `threads`: rayon threads (None: all cores).
    #[staticmethod]
    #[pyo3(signature = (joints, specs, threads=None))]
    fn joints(
        joints: Vec<PyRef<'_, PyJoint>>,
        specs: Vec<Bound<'_, PyDict>>,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if joints.len() != specs.len() {
            return Err(parameter_error("specs", "one spec per joint".into()));
        }
        let mut copies = Vec::with_capacity(joints.len());
        for (j, d) in joints.iter().zip(&specs) {
            let (_, p) = prepare(j, d)?;
            let s = JointStepper::new(p.plant, &p.scenario, &p.config).py()?;
            copies.push(Member::Joint(Box::new(s)));
        }
        Self::from_copies(copies, 1, threads)
    }

    /// N robot plants of `urdf`, copy i with the joints `joints[i]`, adjusters `sigma[i]`
    /// and start `q0[i]` (the other arguments as `RobotPlant`'s, shared).
    #[staticmethod]
    #[pyo3(signature = (urdf, joints, sigma, q0, *, model=None, gravity=None,
        physics_rate=None, integrator=None, rtol=None, atol=None, spring_damping=0.0,
        dissipation=None, noise=None, threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn robots<'py>(
        urdf: &str,
        joints: Vec<Vec<PyRef<'py, PyJoint>>>,
        sigma: Vec<Vec<f64>>,
        q0: Vec<Vec<f64>>,
        model: Option<&str>,
        gravity: Option<[f64; 3]>,
        physics_rate: Option<f64>,
        integrator: Option<&str>,
        rtol: Option<f64>,
        atol: Option<f64>,
        spring_damping: f64,
        dissipation: Option<Bound<'py, PyAny>>,
        noise: Option<Bound<'py, PyAny>>,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if joints.len() != sigma.len() || joints.len() != q0.len() {
            return Err(parameter_error(
                "sigma",
                "joints, sigma and q0 need one entry per copy".into(),
            ));
        }
        let mut copies = Vec::with_capacity(joints.len());
        let mut n = 0;
        for ((js, sg), q) in joints.iter().zip(&sigma).zip(&q0) {
            let (robot, config) = build(&RobotPlantArgs {
                urdf,
                joints: js,
                model,
                gravity,
                physics_rate,
                integrator,
                rtol,
                atol,
                spring_damping,
                dissipation: dissipation.as_ref(),
                noise: noise.as_ref(),
            })?;
            n = robot.n();
            let y0 = initial(n, q, sg)?;
            let s = RobotStepper::new(&robot, &y0, &config).py()?;
            copies.push(Member::Robot(Box::new((robot, s))));
        }
        Self::from_copies(copies, n, threads)
    }

    /// Number of copies.
    fn __len__(&self) -> usize {
        self.copies.len()
    }

    /// Joints per copy.
    #[getter]
    fn n(&self) -> usize {
        self.n
    }

    /// Physics step (s) of copy 0.
    #[getter]
    fn physics_dt(&self) -> f64 {
        self.copies[0].physics_dt()
    }

    /// Status per copy: 0 running, 1 diverged, 2 bad input (stepping skips it until its
    /// reset).
    fn status(&self) -> Vec<u8> {
        self.status.clone()
    }

    /// The error message of each copy that stopped (None: running).
    fn errors(&self) -> Vec<Option<String>> {
        self.errors.clone()
    }

    /// Resets the copies where `mask[i]` (None: all) to `states[i]` (`(N, 6 n)`; None:
    /// their initial states), noise re-seeded with `seed + i` or `seeds[i]` (None:
    /// configured seeds).
    #[pyo3(signature = (states=None, seed=None, mask=None, seeds=None))]
    fn reset(
        &mut self,
        states: Option<PyReadonlyArray2<'_, f64>>,
        seed: Option<u64>,
        mask: Option<Vec<bool>>,
        seeds: Option<Vec<u64>>,
    ) -> PyResult<()> {
        if seeds.as_ref().is_some_and(|s| s.len() != self.copies.len()) {
            return Err(parameter_error("seeds", "one seed per copy".into()));
        }
        let cols = 6 * self.n;
        if let Some(s) = &states {
            self.shape("states", s.shape(), cols)?;
        }
        if let Some(m) = &mask {
            if m.len() != self.copies.len() {
                return Err(parameter_error("mask", "one flag per copy".into()));
            }
        }
        let rows = match &states {
            Some(s) => Some(s.as_slice()?),
            None => None,
        };
        for (i, c) in self.copies.iter_mut().enumerate() {
            if mask.as_ref().is_some_and(|m| !m[i]) {
                continue;
            }
            let row = rows.map(|r| &r[i * cols..(i + 1) * cols]);
            let own = match &seeds {
                Some(s) => Some(s[i]),
                None => seed.map(|s| s.wrapping_add(i as u64)),
            };
            c.reset(row, own).py()?;
            self.status[i] = OK;
            self.errors[i] = None;
        }
        Ok(())
    }

    /// Steps every running copy: motor torques `tau_theta[i]` and set-points `sigma_d[i]`
    /// (`(N, n)` arrays) held over `duration` (s, a whole number of physics steps), then
    /// writes the states into `state_out` (`(N, 6 n)`, blocks `[theta, q, sigma, dtheta,
    /// dq, dsigma]`) and the status into `status_out` (`(N,)`, uint8). A copy that
    /// diverges keeps its last good state.
    fn step(
        &mut self,
        py: Python<'_>,
        tau_theta: PyReadonlyArray2<'_, f64>,
        sigma_d: PyReadonlyArray2<'_, f64>,
        duration: f64,
        mut state_out: PyReadwriteArray2<'_, f64>,
        mut status_out: PyReadwriteArray1<'_, u8>,
    ) -> PyResult<()> {
        let n = self.n;
        self.shape("tau_theta", tau_theta.shape(), n)?;
        self.shape("sigma_d", sigma_d.shape(), n)?;
        self.shape("state_out", state_out.shape(), 6 * n)?;
        if status_out.shape() != [self.copies.len()] {
            return Err(parameter_error(
                "status_out",
                "status_out must have shape (N,)".into(),
            ));
        }
        let steps = steps_of(duration, self.physics_dt())?;
        let serial = self.serial(steps);
        let (tau, sd) = (tau_theta.as_slice()?, sigma_d.as_slice()?);
        let out = state_out.as_slice_mut()?;
        let st = status_out.as_slice_mut()?;
        let mut copies = std::mem::take(&mut self.copies);
        let mut status = std::mem::take(&mut self.status);
        let mut errors = std::mem::take(&mut self.errors);
        let one = |((((c, s), e), (t, d)), (o, so)): Row<'_>| {
            if *s == OK {
                if let Err(err) = c.advance(t, d, duration) {
                    *s = if matches!(err, varistiff_core::VsaError::Diverged { .. }) {
                        DIVERGED
                    } else {
                        BAD_INPUT
                    };
                    *e = Some(c.failure(&err));
                }
            }
            c.write_state(o);
            *so = *s;
        };
        if serial {
            py.allow_threads(|| {
                copies
                    .iter_mut()
                    .zip(status.iter_mut())
                    .zip(errors.iter_mut())
                    .zip(tau.chunks(n).zip(sd.chunks(n)))
                    .zip(out.chunks_mut(6 * n).zip(st.iter_mut()))
                    .for_each(one)
            });
        } else {
            self.run(py, || {
                copies
                    .par_iter_mut()
                    .zip(status.par_iter_mut())
                    .zip(errors.par_iter_mut())
                    .zip(tau.par_chunks(n).zip(sd.par_chunks(n)))
                    .zip(out.par_chunks_mut(6 * n).zip(st.par_iter_mut()))
                    .with_min_len(8)
                    .for_each(one)
            });
        }
        self.copies = copies;
        self.status = status;
        self.errors = errors;
        Ok(())
    }

    /// Writes the states (`(N, 6 n)`) into `out`.
    fn state_into(&self, mut out: PyReadwriteArray2<'_, f64>) -> PyResult<()> {
        self.shape("out", out.shape(), 6 * self.n)?;
        let n = self.n;
        for (c, o) in self
            .copies
            .iter()
            .zip(out.as_slice_mut()?.chunks_mut(6 * n))
        {
            c.write_state(o);
        }
        Ok(())
    }

    /// Writes what the sensors measure now (`(N, 5 n)`, blocks `[theta, q, sigma,
    /// dtheta, dq]`, with each copy's noise) into `out`.
    fn measure_into(&mut self, mut out: PyReadwriteArray2<'_, f64>) -> PyResult<()> {
        self.shape("out", out.shape(), 5 * self.n)?;
        let n = self.n;
        for (c, o) in self
            .copies
            .iter_mut()
            .zip(out.as_slice_mut()?.chunks_mut(5 * n))
        {
            c.write_measurement(n, o);
        }
        Ok(())
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyVectorPlant>()
}
