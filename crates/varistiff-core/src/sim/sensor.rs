//! The measurement the controller sees: the true state with optional seeded Gaussian noise
//! and quantisation.

use super::config::SensorNoise;
use crate::controller::Measurement;
use crate::dynamics::State;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;

/// A sensor with its random generator (allocation-free per sample).
#[derive(Clone, Debug)]
pub(crate) struct Sensor {
    noise: Option<(SensorNoise, Pcg64)>,
}

impl Sensor {
    pub(crate) fn new(noise: Option<SensorNoise>) -> Self {
        Self {
            noise: noise.map(|n| (n, Pcg64::seed_from_u64(n.seed))),
        }
    }

    pub(crate) fn measure(&mut self, t: f64, s: &State) -> Measurement {
        let mut v = [s.theta, s.dtheta, s.q, s.dq, s.sigma, s.dsigma];
        if let Some((n, rng)) = &mut self.noise {
            let std = n.std.as_array();
            let qs = n.quantization.as_array();
            for i in 0..6 {
                if std[i] > 0.0 {
                    let z: f64 = rng.sample(StandardNormal);
                    v[i] += std[i] * z;
                }
                if qs[i] > 0.0 {
                    v[i] = (v[i] / qs[i]).round() * qs[i];
                }
            }
        }
        Measurement {
            t,
            theta: v[0],
            dtheta: v[1],
            q: v[2],
            dq: v[3],
            sigma: v[4],
            dsigma: v[5],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::config::Channels;

    #[test]
    fn noise_is_seeded_and_quantisation_rounds() {
        let n = SensorNoise {
            std: Channels {
                q: 0.01,
                ..Channels::default()
            },
            quantization: Channels {
                theta: 0.001,
                ..Channels::default()
            },
            seed: 7,
        };
        let s = State::at_rest(0.12345, 0.5, 0.0);
        let mut a = Sensor::new(Some(n));
        let mut b = Sensor::new(Some(n));
        let ma = a.measure(0.0, &s);
        let mb = b.measure(0.0, &s);
        assert_eq!(ma, mb);
        assert!(ma.q != 0.5);
        assert!((ma.theta - 0.123).abs() < 1e-12);
        assert_eq!(ma.dq, 0.0);
        let mut c = Sensor::new(None);
        assert_eq!(c.measure(0.0, &s).q, 0.5);
    }
}
