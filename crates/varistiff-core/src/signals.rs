//! The logged signals: one table of name, unit, meaning and value per column.
//!
//! **To add a signal, add one line to the `signal_table!` invocation below** (a robot's:
//! a line in the `ROBOT_JOINT` or `ROBOT_TOTAL` list of `robot_table!`). Everything else
//! reads this table: the [`Signal`] enum, [`SIGNAL_NAMES`], [`N_SIGNALS`], [`SIGNALS`]
//! (units and descriptions), the simulator's logged row ([`joint_row`], `sim::simulate`),
//! the C ABI (`vst_signal_count`, `vst_signal_name`, `vst_signal_unit`,
//! `vst_signal_description`, `vst_plant_log_row`), the Python glue (`_core.SIGNALS`,
//! `_core.SIGNAL_NAMES`, the signal buffer, CSV and Parquet), Python's `COLUMNS` and
//! `UNITS`, and the column table of `docs/results.md`, which the test
//! `signals::tests::the_results_doc_lists_the_table` checks and
//! `VARISTIFF_BLESS=1 cargo test -p varistiff-core --lib signals::tests::` rewrites.
//!
//! A value is an expression of `p`: the fields of the [`JointSample`] (the simulator's
//! values at a logged control instant) plus `p.spring` (`plant.spring(state)`) and
//! `p.energy`. A signal that needs a quantity not in the sample adds a field there and
//! sets it in its two producers, `sim::runner` and the C ABI's `vst_plant_log_row`.

use core::ffi::CStr;

use crate::controller::Command;
use crate::dynamics::{Energy, Plant, SpringState, State, StateDerivative};

/// One logged signal's description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SignalInfo {
    /// Its name (the CSV column, the Python key).
    pub name: &'static str,
    /// Its unit ("-" for a ratio or a flag).
    pub unit: &'static str,
    /// One line on what it is.
    pub description: &'static str,
    /// `name` NUL-terminated (for the C ABI).
    pub c_name: &'static CStr,
    /// `unit` NUL-terminated.
    pub c_unit: &'static CStr,
    /// `description` NUL-terminated.
    pub c_description: &'static CStr,
}

/// A NUL-terminated copy of a literal (compile-time).
macro_rules! c_str {
    ($s:expr) => {
        match CStr::from_bytes_with_nul(concat!($s, "\0").as_bytes()) {
            Ok(c) => c,
            Err(_) => panic!("a signal's text holds a NUL"),
        }
    };
}

/// Defines the signal enum, the tables and the row function from one list of
/// `Variant "name" ["unit"] "description" => |p| value;`.
macro_rules! signal_table {
    ($( $var:ident $name:literal [$unit:literal] $doc:literal => |$p:ident| $value:expr; )*) => {
        /// The logged signals, in storage order (the columns of `trajectory.csv`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[repr(usize)]
        pub enum Signal {
            $( #[doc = concat!("`", $name, "` (", $unit, "): ", $doc, ".")] $var, )*
        }

        /// Every signal's name, unit and description, in storage order.
        pub const SIGNALS: [SignalInfo; N_SIGNALS] = [
            $( SignalInfo {
                name: $name,
                unit: $unit,
                description: $doc,
                c_name: c_str!($name),
                c_unit: c_str!($unit),
                c_description: c_str!($doc),
            }, )*
        ];

        /// Number of signals.
        pub const N_SIGNALS: usize = [$($name),*].len();

        /// Signal names in storage order (the Python layer uses them as keys).
        pub const SIGNAL_NAMES: [&str; N_SIGNALS] = [$($name),*];

        /// Every signal in storage order.
        pub const ALL: [Signal; N_SIGNALS] = [$(Signal::$var),*];

        /// The logged row of `sample`, in [`Signal`] order (the simulator's log and the C
        /// ABI's `vst_plant_log_row`). No allocation.
        #[inline(always)]
        pub fn joint_row(sample: &JointSample<'_>) -> [f64; N_SIGNALS] {
            let spring = sample.plant.spring(sample.state);
            joint_row_with(sample, &spring)
        }

        /// [`joint_row`] from the spring evaluation at hand, `spring` =
        /// `sample.plant.spring(sample.state)` (the simulator's, from its tick's
        /// derivative).
        #[inline(always)]
        pub fn joint_row_with(sample: &JointSample<'_>, spring: &SpringState) -> [f64; N_SIGNALS] {
            let energy = sample.plant.energy_with(sample.state, spring);
            let point = Point { s: sample, spring, energy: &energy };
            [$( { let $p = &point; $value }, )*]
        }
    };
}

signal_table! {
    T "t" ["s"] "time" => |p| p.t;
    Theta "theta" ["rad"] "motor angle, link side of the gear" => |p| p.state.theta;
    Q "q" ["rad"] "link angle" => |p| p.state.q;
    Sigma "sigma" ["m or rad"] "stiffness adjuster position (m for the cam-roller element)"
        => |p| p.state.sigma;
    Phi "phi" ["rad"] "deflection theta - q" => |p| p.state.phi();
    Dtheta "dtheta" ["rad/s"] "motor velocity" => |p| p.state.dtheta;
    Dq "dq" ["rad/s"] "link velocity" => |p| p.state.dq;
    Dsigma "dsigma" ["m/s or rad/s"] "adjuster velocity" => |p| p.state.dsigma;
    Tau "tau" ["N m"] "spring torque dV/dtheta, element plus end-stop spring, eq. (7)"
        => |p| p.plant.potential_gradient_with(p.state, p.spring)[0];
    KPhi "k_phi" ["N m/rad"] "instantaneous stiffness of the element, eq. (10)"
        => |p| p.spring.element.k_phi;
    TauM "tau_m" ["N m"] "motor torque applied (after saturation)" => |p| p.derivative.tau_m;
    TauSigma "tau_sigma" ["N or N m"]
        "adjuster drive force/torque (servo output, or dV/dsigma for a kinematic sigma)"
        => |p| p.derivative.tau_sigma;
    TauExt "tau_ext" ["N m"] "external torque on the link" => |p| p.tau_ext;
    QD "q_d" ["rad"] "desired link angle" => |p| p.q_d;
    ThetaD "theta_d" ["rad"] "desired motor angle from the controller" => |p| p.command.theta_d;
    SigmaD "sigma_d" ["m or rad"] "adjuster set-point from the controller"
        => |p| p.command.sigma_d;
    TauD "tau_d" ["N m"] "desired torque (13) from the controller (0 if none)"
        => |p| p.command.tau_d;
    EKin "E_kin" ["J"] "kinetic energy" => |p| p.energy.kinetic;
    EPot "E_pot" ["J"] "potential energy: element, end stop and gravity" => |p| p.energy.potential;
    EDiss "E_diss" ["J"] "energy dissipated since t = 0" => |p| p.e_diss;
    WIn "W_in" ["J"] "input work since t = 0: motor, external torque, adjuster" => |p| p.w_in;
    Kp "kp" ["N m/rad"] "gain k_p of controller (12) in use (0 if none)" => |p| p.command.gains.kp;
    Kd "kd" ["N m s/rad"] "gain k_d in use (0 if none)" => |p| p.command.gains.kd;
    Kt "kt" ["-"] "gain k_t in use (0 if none)" => |p| p.command.gains.kt;
    Ks "ks" ["s"] "gain k_s in use (0 if none)" => |p| p.command.gains.ks;
    BoundsActive "bounds_active" ["-"] "1 where a gain bound was active, else 0"
        => |p| if p.command.bounds_active { 1.0 } else { 0.0 };
}

/// What one logged sample of the single joint is computed from: the values at a control
/// instant, after the controller's command was applied (its set-point) and the state
/// derivative under the held inputs was evaluated.
#[derive(Clone, Copy, Debug)]
pub struct JointSample<'a> {
    /// Time (s).
    pub t: f64,
    /// The plant.
    pub plant: &'a Plant,
    /// The state at `t`.
    pub state: &'a State,
    /// The state derivative under the held inputs (its `tau_m`, `tau_sigma`).
    pub derivative: &'a StateDerivative,
    /// The controller's command.
    pub command: &'a Command,
    /// Link reference q_d (rad).
    pub q_d: f64,
    /// External torque on the link (N m).
    pub tau_ext: f64,
    /// Dissipated energy since t = 0 (J).
    pub e_diss: f64,
    /// Input work since t = 0 (J).
    pub w_in: f64,
}

/// A sample with the evaluations several signals share (one spring evaluation for the
/// stiffness, the energy and dV/dtheta); the sample's own fields through `Deref`.
struct Point<'a, 'b> {
    s: &'b JointSample<'a>,
    spring: &'b SpringState,
    energy: &'b Energy,
}

impl<'a> core::ops::Deref for Point<'a, '_> {
    type Target = JointSample<'a>;
    #[inline(always)]
    fn deref(&self) -> &JointSample<'a> {
        self.s
    }
}

impl Signal {
    /// The signal's name in [`SIGNAL_NAMES`].
    pub const fn name(self) -> &'static str {
        SIGNAL_NAMES[self as usize]
    }

    /// The signal's name, unit and description.
    pub const fn info(self) -> &'static SignalInfo {
        &SIGNALS[self as usize]
    }
}

/// The signal named `name`, or `None`.
pub fn signal_by_name(name: &str) -> Option<Signal> {
    SIGNAL_NAMES.iter().position(|n| *n == name).map(|i| ALL[i])
}

/// Defines a robot signal list from `LIST, row_fn(Sample) { Variant => |p| value, ... }`:
/// the const `LIST` of [`Signal`]s (names, units and descriptions are the joint's table's)
/// and `row_fn`, the values in the list's order.
macro_rules! robot_table {
    (
        $(#[$m:meta])*
        $list:ident, $row:ident($sample:ty) { $( $var:ident => |$p:ident| $value:expr, )* }
    ) => {
        $(#[$m])*
        pub const $list: [Signal; [$(Signal::$var),*].len()] = [$(Signal::$var),*];

        /// The values of the list's signals for `sample`, in the list's order.
        #[inline]
        pub fn $row(sample: &$sample) -> [f64; $list.len()] {
            [$( { let $p = sample; $value }, )*]
        }
    };
}

/// What one joint of a robot logs at a control instant.
#[derive(Clone, Copy, Debug)]
pub struct RobotJointSample<'a> {
    /// The joint's transmission.
    pub plant: &'a Plant,
    /// The joint's state.
    pub state: &'a State,
    /// The spring evaluated at `state` (`plant.spring(state)`).
    pub spring: &'a SpringState,
    /// Applied (saturated) motor torque (N m).
    pub tau_m: f64,
    /// Link reference q_d (rad).
    pub q_d: f64,
}

/// What a robot logs once for all joints at a control instant.
#[derive(Clone, Copy, Debug)]
pub struct RobotTotalSample {
    /// Kinetic energy (J).
    pub kinetic: f64,
    /// Potential energy: springs, end stops and gravity, zero gravity potential at q = 0 (J).
    pub potential: f64,
    /// Dissipated energy since t = 0 (J).
    pub e_diss: f64,
    /// Input work since t = 0 (J).
    pub w_in: f64,
}

robot_table! {
    /// A robot's per-joint signals, in storage order; joint i (counted from 1) gets the
    /// suffix `_i`. Names, units and meanings are the single joint's.
    ROBOT_JOINT, robot_joint_row(RobotJointSample<'_>) {
        Theta => |p| p.state.theta,
        Q => |p| p.state.q,
        Sigma => |p| p.state.sigma,
        Phi => |p| p.state.phi(),
        Dtheta => |p| p.state.dtheta,
        Dq => |p| p.state.dq,
        Tau => |p| p.plant.potential_gradient_with(p.state, p.spring)[0],
        KPhi => |p| p.spring.element.k_phi,
        TauM => |p| p.tau_m,
        QD => |p| p.q_d,
    }
}

robot_table! {
    /// A robot's whole-robot signals, after the per-joint ones.
    ROBOT_TOTAL, robot_total_row(RobotTotalSample) {
        EKin => |p| p.kinetic,
        EPot => |p| p.potential,
        EDiss => |p| p.e_diss,
        WIn => |p| p.w_in,
    }
}

/// The names of a list of signals (compile-time).
const fn names<const N: usize>(list: [Signal; N]) -> [&'static str; N] {
    let mut out = [""; N];
    let mut i = 0;
    while i < N {
        out[i] = list[i].name();
        i += 1;
    }
    out
}

/// The names of [`ROBOT_JOINT`].
pub const ROBOT_JOINT_SIGNALS: [&str; ROBOT_JOINT.len()] = names(ROBOT_JOINT);

/// The names of [`ROBOT_TOTAL`].
pub const ROBOT_TOTAL_SIGNALS: [&str; ROBOT_TOTAL.len()] = names(ROBOT_TOTAL);

/// The column table of `docs/results.md` (one row per signal: name, unit, meaning).
pub fn markdown_table() -> String {
    rows(SIGNALS.iter().map(|i| (i.name.to_string(), i)))
}

/// The robot's column table of `docs/results.md`: the per-joint signals as `name_i`, then
/// the totals.
pub fn robot_markdown_table() -> String {
    let per_joint = ROBOT_JOINT
        .iter()
        .map(|s| (format!("{}_i", s.name()), s.info()));
    rows(per_joint.chain(ROBOT_TOTAL.iter().map(|s| (s.name().to_string(), s.info()))))
}

fn rows<'a>(rows: impl Iterator<Item = (String, &'a SignalInfo)>) -> String {
    let mut s = String::from("| column | unit | meaning |\n|---|---|---|\n");
    for (name, i) in rows {
        s.push_str(&format!("| `{name}` | {} | {} |\n", i.unit, i.description));
    }
    s
}

#[cfg(test)]
mod tests;
