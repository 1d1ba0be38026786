//! Parses the plain dicts of `varistiff.scenario` (each with a "kind") into core types.
//! Conversion only: every value is validated by the core's own constructors.
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::dynamics::{Adjuster, Dissipation, Gravity, ModelKind, PlantParams, State};
use varistiff_core::sim::{
    Channels, ExternalTorque, Integrator, PulseShape, Reference, Scenario, SensorNoise, SimConfig,
};

use crate::errors::{parameter_error, IntoPy};

/// `d[key]` as f64, or `default` when absent or None.
pub fn f(d: &Bound<'_, PyDict>, key: &str, default: f64) -> PyResult<f64> {
    match d.get_item(key)? {
        Some(v) if !v.is_none() => v.extract::<f64>(),
        _ => Ok(default),
    }
}

/// `d[key]` as a string, or `default`.
pub fn s(d: &Bound<'_, PyDict>, key: &str, default: &str) -> PyResult<String> {
    match d.get_item(key)? {
        Some(v) if !v.is_none() => v.extract::<String>(),
        _ => Ok(default.to_string()),
    }
}

/// `d[key]` as a sub-dict, if present and not None.
pub fn sub<'py>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Option<Bound<'py, PyDict>>> {
    match d.get_item(key)? {
        Some(v) if !v.is_none() => Ok(Some(v.downcast_into::<PyDict>()?)),
        _ => Ok(None),
    }
}

fn kind(d: &Bound<'_, PyDict>) -> PyResult<String> {
    s(d, "kind", "")
}

pub fn reference(d: &Bound<'_, PyDict>) -> PyResult<Reference> {
    let r = match kind(d)?.as_str() {
        "hold" => Reference::Hold { q: f(d, "q", 0.0)? },
        "step" => Reference::SmoothStep {
            q0: f(d, "q0", 0.0)?,
            q1: f(d, "q1", 0.0)?,
            t0: f(d, "t0", 0.0)?,
            duration: f(d, "duration", 0.3)?,
        },
        "ramp" => Reference::Ramp {
            q0: f(d, "q0", 0.0)?,
            rate: f(d, "rate", 0.0)?,
            t0: f(d, "t0", 0.0)?,
            duration: f(d, "duration", 1.0)?,
        },
        "rect_velocity" => Reference::VelocityProfile {
            q0: f(d, "q0", 0.0)?,
            velocity: f(d, "velocity", 0.0)?,
            t0: f(d, "t0", 0.0)?,
            duration: f(d, "duration", 1.0)?,
            edge: f(d, "edge", 0.05)?,
        },
        k => {
            return Err(parameter_error(
                "reference",
                format!("reference kind {k:?} is unknown: hold, step, ramp, rect_velocity"),
            ))
        }
    };
    r.validate().py()?;
    Ok(r)
}

pub fn disturbance(d: Option<&Bound<'_, PyDict>>) -> PyResult<ExternalTorque> {
    let Some(d) = d else {
        return Ok(ExternalTorque::None);
    };
    let e = match kind(d)?.as_str() {
        "none" => ExternalTorque::None,
        "constant" => ExternalTorque::Constant {
            tau: f(d, "tau", 0.0)?,
        },
        "pulse" => ExternalTorque::Pulse {
            amplitude: f(d, "amplitude", 0.0)?,
            t0: f(d, "t0", 0.0)?,
            duration: f(d, "width", 0.01)?,
            shape: if s(d, "shape", "smooth")? == "rectangular" {
                PulseShape::Rectangular
            } else {
                PulseShape::Smooth
            },
        },
        "wall" => ExternalTorque::Wall {
            q_wall: f(d, "q_wall", 0.0)?,
            stiffness: f(d, "stiffness", 1e4)?,
            damping: f(d, "damping", 5.0)?,
            blend: f(d, "blend", 1e-3)?,
            side: f(d, "side", 1.0)?,
        },
        k => {
            return Err(parameter_error(
                "disturbance",
                format!("disturbance kind {k:?} is unknown: constant, pulse, wall"),
            ))
        }
    };
    e.validate().py()?;
    Ok(e)
}

pub fn gravity(d: Option<&Bound<'_, PyDict>>) -> PyResult<Gravity> {
    match d {
        None => Ok(Gravity::None),
        Some(d) => Gravity::pendulum(f(d, "mass", 0.0)?, f(d, "com", 0.0)?, f(d, "g", 9.81)?).py(),
    }
}

pub fn dissipation(d: Option<&Bound<'_, PyDict>>) -> PyResult<Dissipation> {
    let def = Dissipation::default();
    let Some(d) = d else { return Ok(def) };
    let out = Dissipation {
        d_phi: f(d, "d_phi", def.d_phi)?,
        tau_f_phi: f(d, "tau_f_phi", def.tau_f_phi)?,
        b_theta: f(d, "b_theta", def.b_theta)?,
        fc_theta: f(d, "fc_theta", def.fc_theta)?,
        b_q: f(d, "b_q", def.b_q)?,
        fc_q: f(d, "fc_q", def.fc_q)?,
        b_sigma: f(d, "b_sigma", def.b_sigma)?,
        v_s: f(d, "v_s", def.v_s)?,
    };
    out.validate().py()?;
    Ok(out)
}

pub fn adjuster(d: Option<&Bound<'_, PyDict>>) -> PyResult<Adjuster> {
    let Some(d) = d else {
        return Ok(Adjuster::default());
    };
    let a = match kind(d)?.as_str() {
        "ideal" => Adjuster::Ideal,
        "kinematic" => Adjuster::Kinematic {
            time_constant: f(d, "time_constant", 0.01)?,
            rate_max: f(d, "rate_max", f64::INFINITY)?,
        },
        "pd" => Adjuster::PdServo {
            kp: f(d, "kp", 1e4)?,
            kd: f(d, "kd", 100.0)?,
            tau_max: f(d, "tau_max", f64::INFINITY)?,
            load_compensation: f(d, "load_compensation", 1.0)? != 0.0,
        },
        k => {
            return Err(parameter_error(
                "adjuster",
                format!("adjuster kind {k:?} is unknown: ideal, kinematic, pd"),
            ))
        }
    };
    a.validate().py()?;
    Ok(a)
}

pub fn plant_params(d: &Bound<'_, PyDict>) -> PyResult<PlantParams> {
    let model = match s(d, "model", "reduced")?.as_str() {
        "full" => ModelKind::Full,
        "reduced" => ModelKind::Reduced,
        m => {
            return Err(parameter_error(
                "model",
                format!("model = {m:?} is unknown: full, reduced"),
            ))
        }
    };
    Ok(PlantParams {
        gravity: gravity(sub(d, "gravity")?.as_ref())?,
        dissipation: dissipation(sub(d, "dissipation")?.as_ref())?,
        adjuster: adjuster(sub(d, "adjuster")?.as_ref())?,
        ..PlantParams::new(model)
    })
}

pub fn initial(d: Option<&Bound<'_, PyDict>>, sigma: f64) -> PyResult<State> {
    let Some(d) = d else {
        return Ok(State::at_rest(0.0, 0.0, sigma));
    };
    Ok(State {
        theta: f(d, "theta", 0.0)?,
        q: f(d, "q", 0.0)?,
        sigma: f(d, "sigma", sigma)?,
        dtheta: f(d, "dtheta", 0.0)?,
        dq: f(d, "dq", 0.0)?,
        dsigma: 0.0,
    })
}

pub fn scenario(d: &Bound<'_, PyDict>, sigma: f64) -> PyResult<Scenario> {
    let reference = match sub(d, "reference")? {
        Some(r) => reference(&r)?,
        None => Reference::Hold { q: 0.0 },
    };
    Ok(Scenario {
        initial: initial(sub(d, "initial")?.as_ref(), sigma)?,
        reference,
        disturbance: disturbance(sub(d, "disturbance")?.as_ref())?,
    })
}

pub fn noise(d: Option<&Bound<'_, PyDict>>) -> PyResult<Option<SensorNoise>> {
    let Some(d) = d else { return Ok(None) };
    let ch = |pfx: &str| -> PyResult<Channels> {
        Ok(Channels {
            theta: f(d, &format!("theta_{pfx}"), 0.0)?,
            dtheta: f(d, &format!("dtheta_{pfx}"), 0.0)?,
            q: f(d, &format!("q_{pfx}"), 0.0)?,
            dq: f(d, &format!("dq_{pfx}"), 0.0)?,
            sigma: 0.0,
            dsigma: 0.0,
        })
    };
    let seed = match d.get_item("seed")? {
        Some(v) if !v.is_none() => v.extract::<u64>()?,
        _ => 0,
    };
    Ok(Some(SensorNoise {
        std: ch("std")?,
        quantization: ch("quant")?,
        seed,
    }))
}

pub fn config(d: &Bound<'_, PyDict>) -> PyResult<SimConfig> {
    let def = SimConfig::default();
    let integrator = match s(d, "integrator", "rk4")?.as_str() {
        "rk4" => Integrator::Rk4,
        "semi-implicit" | "semi_implicit" | "symplectic" => Integrator::SemiImplicitEuler,
        m => {
            return Err(parameter_error(
                "integrator",
                format!("integrator = {m:?} is unknown: rk4, semi-implicit"),
            ))
        }
    };
    let log_every = match d.get_item("log_every")? {
        Some(v) if !v.is_none() => v.extract::<usize>()?,
        _ => 1,
    };
    let cfg = SimConfig {
        physics_dt: f(d, "physics_dt", def.physics_dt)?,
        control_dt: f(d, "control_dt", def.control_dt)?,
        duration: f(d, "duration", def.duration)?,
        integrator,
        log_every,
        noise: noise(sub(d, "noise")?.as_ref())?,
        bounds: def.bounds,
    };
    cfg.validate().py()?;
    Ok(cfg)
}
