//! The element spec: every elastic element kind as plain data, the one description of an
//! element that every front end reads (Python's constructors and joint files, the
//! identification, the robustness study's model errors, the fuzz targets and the C ABI's
//! TOML entry point).
//!
//! [`ElementSpec`] is internally tagged by `kind` (the names of
//! [`ElasticElement::kind`]); a cam-roller's `profile` is tagged the same way
//! (`circular_groove`, `polynomial`, `spline`). Every parameter is required (a joint file
//! that forgets one is an error, not a silent default); unknown keys are errors.
//! [`ElementSpec::build`] validates (typed [`crate::VsaError`] naming the parameter and its
//! range, from the element constructors) and [`ElasticElement::spec`] gives the spec back:
//! `build(spec())` is the same element, bit for bit.
//!
//! Each kind's `Default` is the element of the built-in joint of that kind
//! (`crate::catalog`: the representative DLR VS-Joint and QA-Joint, the SEA, and the
//! VIACTORS toolbox defaults of qbmove and BAVS); the catalog builds its joints from these,
//! so the values live here once. [`ELEMENT_KINDS`] lists the kinds with their parameters'
//! units and ranges (for Python's docstrings and checks, docs/elements.md's table, errors).

use serde::{Deserialize, Serialize};

use crate::elastic::{
    Bavs, CamProfile, CamRollerSpring, ElasticElement, LinearSpring, QuasiAntagonistic,
    SinhAntagonistic,
};
use crate::error::{Result, VsaError};

/// An elastic element of any kind, as data (`kind` is the tag).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ElementSpec {
    /// Cam disk, roller and linear spring (DLR VS-Joint, eqs. (3), (7), (10)).
    CamRoller(CamRollerSpec),
    /// Quasi-antagonistic exponential law (DLR QA-Joint, eqs. (19)-(20)).
    QuasiAntagonistic(QuasiAntagonisticSpec),
    /// Linear spring (series elastic actuator).
    Linear(LinearSpec),
    /// Antagonistic sinh springs, two motors (qbmove).
    SinhAntagonistic(SinhAntagonisticSpec),
    /// Bidirectional antagonistic springs with cams, two motors (DLR BAVS).
    Bavs(BavsSpec),
}

/// Parameters of [`CamRollerSpring`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CamRollerSpec {
    /// Spring rate (N/m, > 0).
    pub k: f64,
    /// Smallest spring preload (m, 0 <= sigma_min < sigma_max).
    pub sigma_min: f64,
    /// Largest spring preload (m, > sigma_min).
    pub sigma_max: f64,
    /// Deflection limit (rad, > 0, inside the profile's domain).
    pub phi_max: f64,
    /// The cam lift f(phi).
    pub profile: CamProfileSpec,
}

/// A cam lift profile as data (the parametric families and spline samples of
/// [`CamProfile`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum CamProfileSpec {
    /// f = rho - sqrt(rho^2 - (radius phi)^2).
    CircularGroove {
        /// Groove radius (m, > 0).
        rho: f64,
        /// Contact radius of the roller on the cam (m, > 0; phi_max < rho / radius).
        radius: f64,
    },
    /// f = c2 phi^2 + c4 phi^4 + c6 phi^6 + c8 phi^8.
    Polynomial {
        /// [c2, c4, c6, c8] (m/rad^2, m/rad^4, m/rad^6, m/rad^8; c2 > 0, the others >= 0).
        coeffs: [f64; 4],
    },
    /// Even C2 cubic spline through samples f(phi) at phi >= 0.
    Spline {
        /// Deflections (rad, >= 4, strictly increasing from 0; the last >= phi_max).
        phi_samples: Vec<f64>,
        /// Lifts at those deflections (m, f(0) = 0, non-decreasing).
        f_samples: Vec<f64>,
    },
}

/// Parameters of [`QuasiAntagonistic`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuasiAntagonisticSpec {
    /// Torque scale (N m, > 0).
    pub a: f64,
    /// Exponent (1/rad, > 0).
    pub b: f64,
    /// Smallest adjuster position (rad, finite, < sigma_max; larger sigma is softer).
    pub sigma_min: f64,
    /// Largest adjuster position (rad, finite).
    pub sigma_max: f64,
    /// Deflection limit (rad, > 0).
    pub phi_max: f64,
}

/// Parameters of [`LinearSpring`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearSpec {
    /// Stiffness (N m/rad, > 0).
    pub k: f64,
    /// Deflection limit (rad, > 0).
    pub phi_max: f64,
}

/// Parameters of [`SinhAntagonistic`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinhAntagonisticSpec {
    /// Torque scale of one spring (N m, > 0).
    pub k: f64,
    /// Exponent (1/rad, > 0).
    pub a: f64,
    /// Largest co-contraction (rad, 0 < sigma_max < deflection_limit).
    pub sigma_max: f64,
    /// Largest deflection of one spring (rad, > 0).
    pub deflection_limit: f64,
}

/// Parameters of [`Bavs`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BavsSpec {
    /// Torque scale kk a (N m, > 0).
    pub ka: f64,
    /// Torque scale kk b (N m, >= ka).
    pub kb: f64,
    /// Exponent (1/rad, > 0).
    pub ke: f64,
    /// Largest co-contraction (rad, 0 < sigma_max < deflection_limit).
    pub sigma_max: f64,
    /// Largest deflection of one spring (rad, > 0).
    pub deflection_limit: f64,
}

/// Representative DLR VS-Joint: circular-groove cam (rho = 10 mm, contact radius 30 mm),
/// spring 100 kN/m, preload 2..30 mm, deflection limit 0.2 rad.
impl Default for CamRollerSpec {
    fn default() -> Self {
        Self {
            k: 100_000.0,
            sigma_min: 0.002,
            sigma_max: 0.030,
            phi_max: 0.2,
            profile: CamProfileSpec::CircularGroove {
                rho: 0.010,
                radius: 0.030,
            },
        }
    }
}

/// Representative DLR QA-Joint: a = 15 N m, b = 8 1/rad, sigma in [0, 0.3] rad,
/// deflection limit 0.2 rad.
impl Default for QuasiAntagonisticSpec {
    fn default() -> Self {
        Self {
            a: 15.0,
            b: 8.0,
            sigma_min: 0.0,
            sigma_max: 0.3,
            phi_max: 0.2,
        }
    }
}

/// The built-in SEA: 300 N m/rad, deflection limit 0.3 rad.
impl Default for LinearSpec {
    fn default() -> Self {
        Self {
            k: 300.0,
            phi_max: 0.3,
        }
    }
}

/// qbmove (VIACTORS toolbox defaults): k = 0.0019 N m, a = 8.9992 1/rad, spring deflection
/// limit 0.8 rad, co-contraction up to 0.6 rad (assumed).
impl Default for SinhAntagonisticSpec {
    fn default() -> Self {
        Self {
            k: 0.0019,
            a: 8.9992,
            sigma_max: 0.6,
            deflection_limit: 0.8,
        }
    }
}

/// DLR BAVS (VIACTORS toolbox defaults): kk a = 0.194 N m, kk b = 0.381 N m,
/// ke = 8.71 1/rad, spring deflection limit 0.27 rad, co-contraction up to 0.17 rad
/// (assumed).
impl Default for BavsSpec {
    fn default() -> Self {
        Self {
            ka: 0.194,
            kb: 0.381,
            ke: 8.71,
            sigma_max: 0.17,
            deflection_limit: 0.27,
        }
    }
}

impl CamProfileSpec {
    /// The validated profile.
    pub fn build(&self) -> Result<CamProfile> {
        match self {
            CamProfileSpec::CircularGroove { rho, radius } => {
                CamProfile::circular_groove(*rho, *radius)
            }
            CamProfileSpec::Polynomial { coeffs } => CamProfile::polynomial(*coeffs),
            CamProfileSpec::Spline {
                phi_samples,
                f_samples,
            } => CamProfile::from_samples(phi_samples, f_samples),
        }
    }

    /// The profile's machine name (`circular_groove`, `polynomial`, `spline`).
    pub fn kind(&self) -> &'static str {
        match self {
            CamProfileSpec::CircularGroove { .. } => "circular_groove",
            CamProfileSpec::Polynomial { .. } => "polynomial",
            CamProfileSpec::Spline { .. } => "spline",
        }
    }
}

impl From<&CamProfile> for CamProfileSpec {
    fn from(p: &CamProfile) -> Self {
        match p {
            CamProfile::CircularGroove { rho, radius } => CamProfileSpec::CircularGroove {
                rho: *rho,
                radius: *radius,
            },
            CamProfile::Polynomial { coeffs } => CamProfileSpec::Polynomial { coeffs: *coeffs },
            CamProfile::Spline(s) => CamProfileSpec::Spline {
                phi_samples: s.knots().to_vec(),
                f_samples: s.values().to_vec(),
            },
        }
    }
}

impl ElementSpec {
    /// The validated element. Errors name the parameter and its valid range.
    pub fn build(&self) -> Result<ElasticElement> {
        Ok(match self {
            ElementSpec::CamRoller(CamRollerSpec {
                k,
                sigma_min,
                sigma_max,
                phi_max,
                profile,
            }) => ElasticElement::CamRoller(CamRollerSpring::new(
                *k,
                profile.build()?,
                *sigma_min,
                *sigma_max,
                *phi_max,
            )?),
            ElementSpec::QuasiAntagonistic(QuasiAntagonisticSpec {
                a,
                b,
                sigma_min,
                sigma_max,
                phi_max,
            }) => ElasticElement::QuasiAntagonistic(QuasiAntagonistic::new(
                *a, *b, *sigma_min, *sigma_max, *phi_max,
            )?),
            ElementSpec::Linear(LinearSpec { k, phi_max }) => {
                ElasticElement::Linear(LinearSpring::new(*k, *phi_max)?)
            }
            ElementSpec::SinhAntagonistic(SinhAntagonisticSpec {
                k,
                a,
                sigma_max,
                deflection_limit,
            }) => ElasticElement::SinhAntagonistic(SinhAntagonistic::new(
                *k,
                *a,
                *sigma_max,
                *deflection_limit,
            )?),
            ElementSpec::Bavs(BavsSpec {
                ka,
                kb,
                ke,
                sigma_max,
                deflection_limit,
            }) => ElasticElement::Bavs(Bavs::new(*ka, *kb, *ke, *sigma_max, *deflection_limit)?),
        })
    }

    /// The kind's machine name (the serde tag, = [`ElasticElement::kind`] of the build).
    pub fn kind(&self) -> &'static str {
        match self {
            ElementSpec::CamRoller(_) => "cam_roller",
            ElementSpec::QuasiAntagonistic(_) => "quasi_antagonistic",
            ElementSpec::Linear(_) => "linear",
            ElementSpec::SinhAntagonistic(_) => "sinh_antagonistic",
            ElementSpec::Bavs(_) => "bavs",
        }
    }

    /// The default spec of `kind` (the built-in joint's element of that kind), or an
    /// error listing the valid kinds.
    pub fn default_of(kind: &str) -> Result<Self> {
        Ok(match kind {
            "cam_roller" => ElementSpec::CamRoller(CamRollerSpec::default()),
            "quasi_antagonistic" => ElementSpec::QuasiAntagonistic(Default::default()),
            "linear" => ElementSpec::Linear(Default::default()),
            "sinh_antagonistic" => ElementSpec::SinhAntagonistic(Default::default()),
            "bavs" => ElementSpec::Bavs(Default::default()),
            _ => {
                return Err(VsaError::Invalid {
                    name: "kind",
                    value: f64::NAN,
                    valid: "cam_roller, quasi_antagonistic, linear, sinh_antagonistic, bavs",
                })
            }
        })
    }
}

impl ElasticElement {
    /// The element as data: [`ElementSpec::build`] of it is this element, bit for bit.
    pub fn spec(&self) -> ElementSpec {
        ElementSpec::from(self)
    }
}

impl From<&ElasticElement> for ElementSpec {
    fn from(e: &ElasticElement) -> Self {
        match e {
            ElasticElement::CamRoller(c) => ElementSpec::CamRoller(CamRollerSpec {
                k: c.k(),
                sigma_min: c.sigma_min(),
                sigma_max: c.sigma_max(),
                phi_max: c.phi_max(),
                profile: c.profile().into(),
            }),
            ElasticElement::QuasiAntagonistic(q) => {
                ElementSpec::QuasiAntagonistic(QuasiAntagonisticSpec {
                    a: q.a(),
                    b: q.b(),
                    sigma_min: q.sigma_min(),
                    sigma_max: q.sigma_max(),
                    phi_max: q.phi_max(),
                })
            }
            ElasticElement::Linear(l) => ElementSpec::Linear(LinearSpec {
                k: l.k(),
                phi_max: l.phi_max(),
            }),
            ElasticElement::SinhAntagonistic(s) => {
                ElementSpec::SinhAntagonistic(SinhAntagonisticSpec {
                    k: s.k(),
                    a: s.a(),
                    sigma_max: s.sigma_max(),
                    deflection_limit: s.deflection_limit(),
                })
            }
            ElasticElement::Bavs(b) => ElementSpec::Bavs(BavsSpec {
                ka: b.ka(),
                kb: b.kb(),
                ke: b.ke(),
                sigma_max: b.sigma_max(),
                deflection_limit: b.deflection_limit(),
            }),
        }
    }
}

impl TryFrom<&ElementSpec> for ElasticElement {
    type Error = VsaError;
    fn try_from(s: &ElementSpec) -> Result<Self> {
        s.build()
    }
}

/// One parameter of an element kind or a cam profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ParamInfo {
    /// The key (spec field, joint-file key, Python keyword).
    pub name: &'static str,
    /// SI unit.
    pub unit: &'static str,
    /// The valid range in words.
    pub valid: &'static str,
    /// What it is.
    pub doc: &'static str,
    /// The value's shape: `number`, `array[4]` or `array` (a list of numbers), `table`.
    pub shape: &'static str,
    /// A torque scale: the torque, stiffness and potential are proportional to it (the
    /// parameters a scaled stiffness map multiplies, e.g. a robustness study's model error).
    pub torque_scale: bool,
}

/// An element kind (or a cam profile): its name, law and parameters, in the order of the
/// constructors' arguments. A cam-roller's `profile` is listed in [`CAM_PROFILES`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct KindInfo {
    /// The `kind` tag.
    pub kind: &'static str,
    /// The mechanism and its law.
    pub doc: &'static str,
    /// Unit of the adjuster position sigma (empty for the cam profiles).
    pub sigma_unit: &'static str,
    /// Its parameters.
    pub params: &'static [ParamInfo],
}

const fn p(
    name: &'static str,
    unit: &'static str,
    valid: &'static str,
    doc: &'static str,
) -> ParamInfo {
    ParamInfo {
        name,
        unit,
        valid,
        doc,
        shape: "number",
        torque_scale: false,
    }
}

/// A torque-scale parameter (see [`ParamInfo::torque_scale`]).
const fn scale(
    name: &'static str,
    unit: &'static str,
    valid: &'static str,
    doc: &'static str,
) -> ParamInfo {
    ParamInfo {
        torque_scale: true,
        ..p(name, unit, valid, doc)
    }
}

/// Every element kind with its parameters (the cam-roller's `profile` table in
/// [`CAM_PROFILES`]).
pub const ELEMENT_KINDS: [KindInfo; 5] = [
    KindInfo {
        kind: "cam_roller",
        doc: "cam disk, roller and linear spring (DLR VS-Joint): V = k/2 (sigma + f(phi))^2, \
              eqs. (3), (7), (10); sigma is the spring preload, larger is stiffer",
        sigma_unit: "m",
        params: &[
            scale("k", "N/m", "> 0", "spring rate"),
            p(
                "sigma_min",
                "m",
                "0 <= sigma_min < sigma_max",
                "smallest spring preload",
            ),
            p("sigma_max", "m", "> sigma_min", "largest spring preload"),
            p(
                "phi_max",
                "rad",
                "> 0, inside the profile's domain",
                "deflection limit",
            ),
            ParamInfo {
                name: "profile",
                unit: "",
                valid: "a table with kind = circular_groove, polynomial or spline",
                doc: "the cam lift f(phi)",
                shape: "table",
                torque_scale: false,
            },
        ],
    },
    KindInfo {
        kind: "quasi_antagonistic",
        doc: "quasi-antagonistic exponential law (DLR QA-Joint): \
              tau = 2 a e^(-b sigma) sinh(b phi), eqs. (19)-(20); larger sigma is softer",
        sigma_unit: "rad",
        params: &[
            scale("a", "N m", "> 0", "torque scale"),
            p("b", "1/rad", "> 0", "exponent"),
            p(
                "sigma_min",
                "rad",
                "finite, < sigma_max",
                "smallest adjuster position",
            ),
            p(
                "sigma_max",
                "rad",
                "finite, > sigma_min",
                "largest adjuster position",
            ),
            p("phi_max", "rad", "> 0", "deflection limit"),
        ],
    },
    KindInfo {
        kind: "linear",
        doc: "linear spring (series elastic actuator): tau = k phi; no adjuster (sigma = 0)",
        sigma_unit: "",
        params: &[
            scale("k", "N m/rad", "> 0", "stiffness"),
            p("phi_max", "rad", "> 0", "deflection limit"),
        ],
    },
    KindInfo {
        kind: "sinh_antagonistic",
        doc: "antagonistic sinh springs, two motors (qbmove): \
              tau = 2 k sinh(a phi) cosh(a sigma); sigma is the co-contraction in [0, sigma_max]",
        sigma_unit: "rad",
        params: &[
            scale("k", "N m", "> 0", "torque scale of one spring"),
            p("a", "1/rad", "> 0", "exponent"),
            p(
                "sigma_max",
                "rad",
                "0 < sigma_max < deflection_limit",
                "largest co-contraction",
            ),
            p(
                "deflection_limit",
                "rad",
                "> 0",
                "largest deflection of one spring",
            ),
        ],
    },
    KindInfo {
        kind: "bavs",
        doc: "bidirectional antagonistic springs with cams, two motors (DLR BAVS): \
              tau = 2 (kb e^(ke sigma) + ka e^(-ke sigma)) sinh(ke phi); sigma is the \
              co-contraction in [0, sigma_max]",
        sigma_unit: "rad",
        params: &[
            scale("ka", "N m", "> 0", "torque scale kk a"),
            scale("kb", "N m", ">= ka", "torque scale kk b"),
            p("ke", "1/rad", "> 0", "exponent"),
            p(
                "sigma_max",
                "rad",
                "0 < sigma_max < deflection_limit",
                "largest co-contraction",
            ),
            p(
                "deflection_limit",
                "rad",
                "> 0",
                "largest deflection of one spring",
            ),
        ],
    },
];

/// The cam-roller's profiles with their parameters.
pub const CAM_PROFILES: [KindInfo; 3] = [
    KindInfo {
        kind: "circular_groove",
        doc: "circular groove: f = rho - sqrt(rho^2 - (radius phi)^2)",
        sigma_unit: "",
        params: &[
            p("rho", "m", "> 0", "groove radius"),
            p(
                "radius",
                "m",
                "> 0 (phi_max < rho / radius)",
                "contact radius of the roller on the cam",
            ),
        ],
    },
    KindInfo {
        kind: "polynomial",
        doc: "even polynomial: f = c2 phi^2 + c4 phi^4 + c6 phi^6 + c8 phi^8",
        sigma_unit: "",
        params: &[ParamInfo {
            name: "coeffs",
            unit: "m/rad^2, m/rad^4, m/rad^6, m/rad^8",
            valid: "c2 > 0, c4, c6, c8 >= 0",
            doc: "[c2, c4, c6, c8]",
            shape: "array[4]",
            torque_scale: false,
        }],
    },
    KindInfo {
        kind: "spline",
        doc: "even C2 cubic spline through samples f(phi) at phi >= 0",
        sigma_unit: "",
        params: &[
            ParamInfo {
                name: "phi_samples",
                unit: "rad",
                valid: "at least 4, strictly increasing from 0, the last >= phi_max",
                doc: "sample deflections",
                shape: "array",
                torque_scale: false,
            },
            ParamInfo {
                name: "f_samples",
                unit: "m",
                valid: "f(0) = 0, non-decreasing, as many as phi_samples",
                doc: "cam lift at the samples",
                shape: "array",
                torque_scale: false,
            },
        ],
    },
];

/// The kind named `kind`, if any.
pub fn kind_info(kind: &str) -> Option<&'static KindInfo> {
    ELEMENT_KINDS.iter().find(|k| k.kind == kind)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds_of(v: &serde_json::Value) -> Vec<String> {
        let mut k: Vec<String> = v
            .as_object()
            .unwrap()
            .keys()
            .filter(|k| *k != "kind")
            .cloned()
            .collect();
        k.sort();
        k
    }

    #[test]
    fn the_listing_names_every_field_of_every_kind() {
        for info in ELEMENT_KINDS {
            let spec = ElementSpec::default_of(info.kind).unwrap();
            assert_eq!(spec.kind(), info.kind);
            assert_eq!(spec.build().unwrap().kind(), info.kind);
            let v = serde_json::to_value(&spec).unwrap();
            assert_eq!(v["kind"], info.kind);
            let mut listed: Vec<String> = info.params.iter().map(|p| p.name.into()).collect();
            listed.sort();
            assert_eq!(kinds_of(&v), listed, "{}", info.kind);
        }
        let profiles = [
            CamProfileSpec::CircularGroove {
                rho: 1.0,
                radius: 1.0,
            },
            CamProfileSpec::Polynomial { coeffs: [1.0; 4] },
            CamProfileSpec::Spline {
                phi_samples: vec![],
                f_samples: vec![],
            },
        ];
        for (info, prof) in CAM_PROFILES.iter().zip(profiles) {
            assert_eq!(prof.kind(), info.kind);
            let v = serde_json::to_value(&prof).unwrap();
            let mut listed: Vec<String> = info.params.iter().map(|p| p.name.into()).collect();
            listed.sort();
            assert_eq!(kinds_of(&v), listed, "{}", info.kind);
        }
        assert!(ElementSpec::default_of("rubber").is_err());
    }

    #[test]
    fn unknown_missing_and_mistyped_keys_are_errors() {
        let bad = [
            (
                r#"{"kind": "bavs", "ka": 1, "kb": 2, "ke": 3, "sigma_max": 0.1, "deflection_limit": 0.3, "kc": 1}"#,
                "kc",
            ),
            (
                r#"{"kind": "bavs", "ka": 1, "kb": 2, "ke": 3, "sigma_max": 0.1}"#,
                "deflection_limit",
            ),
            (
                r#"{"kind": "linear", "k": "big", "phi_max": 0.1}"#,
                "string",
            ),
            (r#"{"kind": "rubber", "k": 1}"#, "rubber"),
            (
                r#"{"kind": "cam_roller", "k": 1, "sigma_min": 0, "sigma_max": 1, "phi_max": 0.1,
                 "profile": {"kind": "polynomial", "coeffs": [1, 2, 3]}}"#,
                "length 3",
            ),
            (
                r#"{"kind": "cam_roller", "k": 1, "sigma_min": 0, "sigma_max": 1, "phi_max": 0.1,
                 "profile": {"kind": "circular_groove", "rho": 1, "radius": 1, "x": 1}}"#,
                "x",
            ),
        ];
        for (json, needle) in bad {
            let err = serde_json::from_str::<ElementSpec>(json)
                .unwrap_err()
                .to_string();
            assert!(err.contains(needle), "{json}: {err}");
        }
    }

    #[test]
    fn a_spec_read_from_json_builds_the_catalogs_element() {
        let json = r#"{"kind": "cam_roller", "k": 100000.0, "sigma_min": 0.002,
            "sigma_max": 0.03, "phi_max": 0.2,
            "profile": {"kind": "circular_groove", "rho": 0.01, "radius": 0.03}}"#;
        let spec: ElementSpec = serde_json::from_str(json).unwrap();
        let vs = crate::catalog::vs_joint().unwrap();
        assert_eq!(&spec.build().unwrap(), vs.element());
    }

    #[test]
    fn build_errors_name_the_parameter() {
        let mut s = BavsSpec::default();
        s.kb = 0.5 * s.ka;
        let e = ElementSpec::Bavs(s).build().unwrap_err();
        assert_eq!(e.parameter(), "kb");
        let e = ElementSpec::CamRoller(CamRollerSpec {
            profile: CamProfileSpec::CircularGroove {
                rho: -1.0,
                radius: 0.03,
            },
            ..Default::default()
        })
        .build()
        .unwrap_err();
        assert_eq!(e.parameter(), "rho");
    }
}
