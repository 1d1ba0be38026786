//! varistiff-core: models, simulation and control of variable stiffness actuators, after
//! Albu-Schaeffer et al., "Dynamic Modelling and Control of Variable Stiffness Actuators".
//! Pure Rust; the Python front lives in the `varistiff-python` crate.

pub mod catalog;
pub mod control;
pub mod controller;
pub mod delay;
pub mod dynamics;
pub mod elastic;
pub mod error;
pub mod joint;
pub mod observer;
pub mod preset;
pub mod rigid;
pub mod robot;
pub mod signals;
pub mod sim;
pub mod spec;

pub use controller::{Command, Controller, Gains, Measurement, ReferenceSample};
pub use elastic::ElasticElement;
pub use error::{Result, VsaError};
pub use joint::{Inertias, Joint};
