//! The parameters of each element kind under its own names (for `joint show --json`).
use pyo3::prelude::*;
use pyo3::types::PyDict;
use varistiff_core::elastic::{CamProfile, ElasticElement};

pub fn fill(e: &ElasticElement, d: &Bound<'_, PyDict>) -> PyResult<()> {
    match e {
        ElasticElement::CamRoller(c) => {
            d.set_item("k", c.k())?;
            match c.profile() {
                CamProfile::CircularGroove { rho, radius } => {
                    d.set_item("profile", "circular_groove")?;
                    d.set_item("rho", *rho)?;
                    d.set_item("radius", *radius)?;
                }
                CamProfile::Polynomial { coeffs } => {
                    d.set_item("profile", "polynomial")?;
                    d.set_item("coeffs", coeffs.to_vec())?;
                }
                CamProfile::Spline(s) => {
                    d.set_item("profile", "spline")?;
                    d.set_item("phi_samples", s.knots().to_vec())?;
                    d.set_item("f_samples", s.values().to_vec())?;
                }
            }
        }
        ElasticElement::QuasiAntagonistic(q) => {
            d.set_item("a", q.a())?;
            d.set_item("b", q.b())?;
        }
        ElasticElement::Linear(l) => {
            d.set_item("k", l.k())?;
        }
        ElasticElement::SinhAntagonistic(s) => {
            d.set_item("k", s.k())?;
            d.set_item("a", s.a())?;
            d.set_item("deflection_limit", s.deflection_limit())?;
        }
        ElasticElement::Bavs(b) => {
            d.set_item("ka", b.ka())?;
            d.set_item("kb", b.kb())?;
            d.set_item("ke", b.ke())?;
            d.set_item("deflection_limit", b.deflection_limit())?;
        }
    }
    Ok(())
}
