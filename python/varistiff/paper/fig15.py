"""Fig. 15: evaluation of the model of the mechanical compliance (Sec. V.B), as a simulated
bench measurement, and the identification that recovers the model from it.

The bench: the VS-Joint with the test bed's friction (:mod:`varistiff.sim.testbed`), the motor
held by its position controller (motor PD, hold 0), the link loaded and unloaded slowly by
a loading device (a sinusoidal external torque, :class:`~varistiff.model.scenario.SineTorque`,
one period of ``PERIOD`` s and a quarter more; the first quarter, the run-in from rest in
which the link rings on the spring, is discarded, leaving one full loop with both branches
at both signs). Measured: the deflection from the test bed's quantised, noisy
encoders, phi_m = theta_m - q_m; the torque by the loading device's torque sensor (Gaussian
noise ``TORQUE_SENSOR_STD``); the deflection rate offline, a central difference of phi_m
over 0.2 s. The
torque transmitted through the mechanism is tau(phi) + d_phi dphi + tau_f tanh(dphi / v_s);
with the motor held the link's bearing friction acts on the same rate, so the bench
measures the sum of both Coulomb terms ("lumped" friction below).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from varistiff.identification import identify
from varistiff.model.joints import joint as builtin_joint
from varistiff.model.scenario import Hold, SineTorque
from varistiff.paper.report import Claim
from varistiff.paper.scenarios import Outcome
from varistiff.results.plots import _mpl
from varistiff.sim.joint import ControllerSpec, simulate
from varistiff.sim.testbed import TestBed

PRESETS = (0.1, 0.5, 1.0)  # three presets: the cam roller needs several (docs/identify.md)
PERIOD = 20.0  # s: one load cycle, ~100x the link's period on the spring (quasi-static)
LOAD_FRACTION = 0.8  # peak load: the torque at this fraction of phi_limit(sigma)
TORQUE_SENSOR_STD = 0.05  # N m: the loading device's torque sensor (assumed, ~0.1 % of 50)
LOG_EVERY = 10  # 100 Hz samples of the measurement
RATE_HALF_WINDOW = 10  # samples: the deflection rate is a central difference over 0.2 s
N_KNOTS = 8  # cam-spline knots of the identification (BIC over 4..12 costs ~10 s more)
SEED = 0


def bench(bed: TestBed | None = None, presets=PRESETS) -> pd.DataFrame:
    """The simulated bench measurement: columns phi, sigma, tau, dphi (measured) and
    phi_true, tau_true (the noise-free deflection and transmitted torque)."""
    bed = bed or TestBed(seed=SEED)
    j = builtin_joint("vs_joint")
    el = j.element
    d_theta, d_q = bed.resolution(j)
    noise = bed.noise(j)
    rng = np.random.default_rng(bed.seed + 15)
    frames = []
    for p in presets:
        sigma = el.sigma_from_fraction(p)
        amp = float(el.torque(LOAD_FRACTION * el.phi_limit(sigma), sigma))
        r = simulate(
            j, ControllerSpec(kind="pd"), sigma=sigma, reference=Hold(0.0),
            disturbance=SineTorque(amplitude=amp, period=PERIOD), duration=1.25 * PERIOD,
            dissipation=bed.dissipation(j), model=bed.model, log_every=LOG_EVERY,
        )
        theta_m = _encoder(r["theta"], d_theta, noise.theta_std, rng)
        q_m = _encoder(r["q"], d_q, noise.q_std, rng)
        keep = r["t"] >= 0.25 * PERIOD  # drop the run-in: the link rings after the start
        phi_m = theta_m - q_m
        frames.append(pd.DataFrame({
            "phi": phi_m,
            "sigma": sigma,
            "tau": -r["tau_ext"] + TORQUE_SENSOR_STD * rng.standard_normal(r.n_samples),
            "dphi": central_difference(phi_m, LOG_EVERY * 1e-3, RATE_HALF_WINDOW),
            "phi_true": r["phi"],
            "tau_true": -r["tau_ext"],
        })[keep])
    return pd.concat(frames, ignore_index=True)


def central_difference(x: np.ndarray, dt: float, h: int) -> np.ndarray:
    """(x[i+h] - x[i-h]) / (2 h dt), np.gradient within h of the ends: the bench's offline
    deflection rate from quantised samples (a wide difference averages the encoder steps)."""
    d = np.gradient(x, dt)
    if x.size > 2 * h:
        d[h:-h] = (x[2 * h:] - x[: -2 * h]) / (2 * h * dt)
    return d


def _encoder(x: np.ndarray, step: float, std: float, rng) -> np.ndarray:
    return np.round((x + std * rng.standard_normal(x.size)) / step) * step


def evaluate(df: pd.DataFrame, bed: TestBed) -> tuple[Any, dict[str, Any]]:
    """Identifies the element and friction from the bench data; returns the result and
    the identified parameters against the true ones."""
    j = builtin_joint("vs_joint")
    el = j.element
    diss = bed.dissipation(j)
    res = identify(df[["phi", "sigma", "tau", "dphi"]], element="cam_roller", v_s=bed.v_s,
                   n_knots=N_KNOTS)
    # the characteristic: identified against true over the measured range at each preset
    errs, peak = [], 0.0
    for sigma in np.unique(df["sigma"]):
        lim = float(np.max(np.abs(df["phi"][df["sigma"] == sigma])))
        phi = np.linspace(-lim, lim, 201)
        true = el.torque(phi, sigma)
        errs.append(res.element.torque(phi, sigma) - true)
        peak = max(peak, float(np.max(np.abs(true))))
    err = np.concatenate(errs)
    lumped = diss.tau_f_phi + diss.fc_q
    ident = {
        "k": res.params["k"],
        "tau_f_phi": res.friction["tau_f_phi"],
        "d_phi": res.friction["d_phi"],
    }
    true = {"k": el.params()["k"], "tau_f_phi": lumped, "d_phi": diss.d_phi}
    m = {
        "identified": ident,
        "identified_stderr": {k: res.stderr.get(k, float("nan")) for k in ident},
        "true": true,
        "true_note": "tau_f_phi true = compliance friction + link bearing friction "
        "(both act on the deflection rate with the motor held)",
        "true_compliance_friction": diss.tau_f_phi,
        "true_link_friction": diss.fc_q,
        "relative_error": {k: (ident[k] - true[k]) / true[k] for k in ident},
        "curve_rms_error": float(np.sqrt(np.mean(err**2))),
        "curve_max_error": float(np.max(np.abs(err))),
        "peak_torque": peak,
        "fit_rmse": res.rmse,
        "torque_sensor_std": TORQUE_SENSOR_STD,
        "hysteresis_band": 2 * res.friction["tau_f_phi"],
        "hysteresis_band_fraction_of_peak": 2 * res.friction["tau_f_phi"] / peak,
        "dead_zone": res.dead_zone(),
        "points": len(df),
    }
    return res, m


def figure(df: pd.DataFrame, res: Any):
    """Measured torque against measured deflection at each preset, the model's curve
    with its hysteresis band, and a zoom on one reversal with the dead zone marked."""
    plt = _mpl()
    j = builtin_joint("vs_joint")
    el = j.element
    tf = res.friction["tau_f_phi"]
    fig, (ax, ar, az) = plt.subplots(1, 3, figsize=(16.5, 5.0))
    sigmas = np.unique(df["sigma"])
    for i, sigma in enumerate(sigmas):
        d = df[df["sigma"] == sigma]
        c = f"C{i}"
        frac = (sigma - el.sigma_range[0]) / (el.sigma_range[1] - el.sigma_range[0])
        ax.plot(d["phi"], d["tau"], ".", ms=1.5, color=c, alpha=0.5,
                label=f"measured, preset {frac:.0%}")
        lim = float(np.max(np.abs(d["phi"])))
        phi = np.linspace(-lim, lim, 301)
        tau = el.torque(phi, sigma)
        ax.plot(phi, tau, "-", color=c, lw=1.2, label=f"model tau(phi, sigma), {frac:.0%}")
        ax.fill_between(phi, tau - tf, tau + tf, color=c, alpha=0.25, lw=0)
        dev = d["tau"] - el.torque(d["phi"].to_numpy(), sigma)
        ar.plot(d["phi"], dev, ".", ms=1.5, color=c, alpha=0.4, label=f"preset {frac:.0%}")
    ax.set_xlabel(r"deflection $\phi = \theta - q$ (rad), from the encoders")
    ax.set_ylabel(r"torque (N m), loading device's sensor")
    ax.set_title("VS-Joint bench: slow loading/unloading, motor held", fontsize="small")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", loc="upper left")
    for sgn in (1, -1):
        ar.axhline(sgn * tf, color="k", ls="--", lw=1.0,
                   label=r"$\pm\tau_f$ (identified): hysteresis band" if sgn > 0 else None)
    ar.set_xlabel(r"$\phi$ (rad)")
    ar.set_ylabel(r"measured torque $-$ model $\tau(\phi_m, \sigma)$ (N m)")
    ar.set_title("hysteresis: loading branch +tau_f, unloading -tau_f; the vertical\n"
                 "jumps at the ends are the dead zone of a reversal", fontsize="small")
    ar.grid(True, alpha=0.3)
    ar.legend(fontsize="x-small", loc="lower right", markerscale=4)
    # zoom on the reversal at the largest load of the stiffest preset
    sigma = sigmas[-1]
    d = df[df["sigma"] == sigma]
    k = int(np.argmax(d["tau_true"].to_numpy()))
    phi_r = float(d["phi_true"].to_numpy()[k])
    tau_r = float(d["tau_true"].to_numpy()[k])
    k_phi = float(el.stiffness(phi_r, sigma))
    w = 6 * tf / k_phi
    near = np.abs(d["phi"] - phi_r) < w
    az.plot(d["phi"][near], d["tau"][near], ".", ms=2.5, color="C2", alpha=0.6,
            label="measured (encoder steps visible)")
    az.plot(d["phi_true"][near], d["tau_true"][near], "-", color="k", lw=0.8,
            label="true transmitted torque (noise-free)")
    phi = np.linspace(phi_r - w, phi_r + w, 101)
    tau = el.torque(phi, sigma)
    az.plot(phi, tau, "C2-", lw=1.2, label="model tau(phi, sigma)")
    az.fill_between(phi, tau - tf, tau + tf, color="C2", alpha=0.2, lw=0,
                    label=r"hysteresis band $\pm\tau_f$ (identified)")
    az.annotate("", xy=(phi_r, tau_r), xytext=(phi_r, tau_r - 2 * tf),
                arrowprops=dict(arrowstyle="<->", color="C3", lw=1.5))
    az.text(0.03, 0.97,
            f"dead zone (red arrow): at the reversal the torque changes by\n2 tau_f = "
            f"{2 * tf:.3f} N m while the deflection stays\n(within 2 tau_f / k_phi = "
            f"{2 * tf / k_phi:.1e} rad)", fontsize=7.5, color="C3", va="top",
            transform=az.transAxes)
    az.set_xlabel(r"$\phi$ (rad)")
    az.set_ylabel("torque (N m)")
    az.set_title("zoom: reversal at the largest load, 100 % preset", fontsize="small")
    az.grid(True, alpha=0.3)
    az.legend(fontsize="x-small", loc="lower right")
    fig.suptitle("Fig. 15: evaluation of the model of the mechanical compliance")
    fig.tight_layout()
    return fig


def fig15(seed: int = SEED) -> Outcome:
    """Fig. 15: the bench measurement, the model against it, the identification."""
    bed = TestBed(seed=seed)
    df = bench(bed)
    res, m = evaluate(df, bed)
    out = Outcome("fig15")
    out.figures["fig15_vs_joint_compliance"] = figure(df, res)
    out.metrics = m
    rel = m["relative_error"]
    out.claims.append(Claim(
        "fig15",
        "the measurement confirms the stiffness characteristic (the identification "
        "recovers the model)",
        f"identified curve vs true: RMS {m['curve_rms_error']:.3f} N m, max "
        f"{m['curve_max_error']:.3f} N m, of a {m['peak_torque']:.0f} N m peak; k "
        f"{rel['k']:+.2%} (margins: RMS < 0.5 % of the peak, k within 2 %)",
        m["curve_rms_error"] < 0.005 * m["peak_torque"] and abs(rel["k"]) < 0.02,
    ))
    out.claims.append(Claim(
        "fig15",
        "the friction of the compliance mechanism is identified",
        f"tau_f {m['identified']['tau_f_phi']:.3f} N m vs {m['true']['tau_f_phi']:.3f} "
        f"(lumped) ({rel['tau_f_phi']:+.1%}; margin: within 10 %)",
        abs(rel["tau_f_phi"]) < 0.10,
    ))
    out.claims.append(Claim(
        "fig15",
        "for the VS-Joint this friction turned out to be very low",
        f"hysteresis band 2 tau_f = {m['hysteresis_band']:.3f} N m = "
        f"{m['hysteresis_band_fraction_of_peak']:.2%} of the peak torque (margin < 1 %; the "
        "bench's friction is an assumption, docs/parameters.md: this checks that the "
        "measurement sees it as low)",
        m["hysteresis_band_fraction_of_peak"] < 0.01,
    ))
    return out
