//! Collision detection and reaction from the spring's own torque: a generalised-momentum
//! observer on the link side ([`MomentumObserver`]), thresholds with an optional band-pass
//! ([`Detector`], the automatic rule in [`detect`]) and the reactions ([`Reaction`]),
//! wrapped around any robot controller ([`ObservedController`]). A joint is the one-link
//! robot. docs/safety.md gives the figures.

mod controller;
pub mod detect;
mod momentum;

pub use controller::{
    softest_preset, ObservedController, ObserverSettings, Reaction, ResidualLog, TorqueSource,
};
pub use detect::{auto_threshold, BandPass, Detection, Detector, ResidualStats};
pub use momentum::MomentumObserver;
