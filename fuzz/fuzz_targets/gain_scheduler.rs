//! `LinearPlant::new` + `schedule` / `schedule_with_stiffness` with arbitrary plants,
//! bounds, warm starts, stiffness specifications and budgets: gains finite and inside the
//! bounds.
#![no_main]
use libfuzzer_sys::fuzz_target;
use varistiff_core::control::{Budget, GainBounds, GainScheduler, LinearPlant, PoleTargets};
use varistiff_core::Gains;
use varistiff_fuzz::Bytes;

fn gains(a: [f64; 4]) -> Gains {
    Gains {
        kp: a[0],
        kd: a[1],
        kt: a[2],
        ks: a[3],
    }
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes::new(data);
    let p = b.f64s::<5>();
    let Ok(plant) = LinearPlant::with_damping(p[0], p[1], p[2], p[3], p[4].abs()) else {
        return;
    };
    let lo = b.f64s::<4>();
    let span = b.f64s::<4>();
    let hi = [
        lo[0] + span[0].abs(),
        lo[1] + span[1].abs(),
        lo[2] + span[2].abs(),
        lo[3] + span[3].abs(),
    ];
    let bounds = GainBounds::new(gains(lo), gains(hi)).unwrap_or_default();
    let iters = 1 + b.u8() as u32 % 60;
    let mut s = GainScheduler::new(bounds, PoleTargets::default(), iters).expect("max_iter");
    // the bounded scheduler (the C ABI's) on every other input, budget 8..=263
    if b.u8() % 2 == 1 {
        let n = 8 + b.u8() as u32;
        s = s.with_budget(Budget::Evaluations(n)).expect("budget");
    }
    s.set_warm_start(gains(b.f64s::<4>()));
    let k_tot = b.f64();
    for _ in 0..2 {
        for out in [s.schedule(&plant), s.schedule_with_stiffness(&plant, k_tot)] {
            match out {
                Ok(o) => {
                    assert!(
                        bounds.contains(&o.gains),
                        "{:?} outside {bounds:?}",
                        o.gains
                    );
                    assert!(o.damping.iter().all(|x| x.is_finite() && x.abs() <= 1.0));
                    assert!(o.cost.is_finite() && o.cost >= 0.0, "cost {}", o.cost);
                }
                Err(e) => assert_eq!(e.parameter(), "k_tot", "{e}"),
            }
        }
    }
});
