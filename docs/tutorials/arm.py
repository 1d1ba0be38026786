# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # An arm with a VSA in every joint
#
# The paper designs its controller (12) on one joint, scheduled on that joint's stiffness
# `k_phi`, link inertia `J_q` and gravity slope `dg/dq`. On an arm all three change with
# the configuration, and the links' inertias couple the joints. Here we load the two
# built-in arms, look at the gain matrices the controllers design, move the arm with the
# decentralised and the modal state feedback and with motor PD, hit it, and let it realise
# a total stiffness. Everything runs in a few seconds.

# %%
import matplotlib.pyplot as plt
import numpy as np
import varistiff as vs
from varistiff.sim.robot import robot_gains

# %% [markdown]
# ## Two arms
#
# `vs.robot(name)` loads a built-in URDF (`vs.builtin_robots()`) and puts one VSA joint
# in every revolute joint (default: the VS-Joint, `"vs_joint"`). The link inertias and the
# gravity come from the URDF.

# %%
print(vs.builtin_robots())
planar = vs.robot("planar_2r")
arm7 = vs.robot("arm7")
for arm in (planar, arm7):
    print(arm, arm.joint_names)

# %% [markdown]
# ## Gain matrices
#
# `varistiff gains --robot planar_2r --controller modal --json` prints what
# `robot_gains` returns: the gains of (12) as n x n matrices in the convention
# `tau_m = tau_ff + Kp e_theta + Kd de_theta + Kt e_tau + Ks de_tau`, the linearised arm
# (`M`, motor inertias `B`, `K` = diag(k_phi), `dg_dq`) and the damping ratios of the
# coupled closed loop's eigenvalues. The decentralised design ("state-feedback") gives
# diagonal matrices and ignores the inertia coupling; the modal one designs every mode of
# M(q) and K + dg/dq and couples the gains back.

# %%
q = [0.3, 1.2]  # rad: a bent elbow
for controller in ("state-feedback", "modal"):
    g = robot_gains(planar, q=q, preset=1.0, controller=controller)
    print(controller)
    print("  Kp =", np.round(g["Kp"], 1).tolist())
    print("  Kd =", np.round(g["Kd"], 2).tolist())
    print("  smallest closed-loop damping:", round(min(g["damping"]), 3))
print("M(q) =", np.round(g["M"], 3).tolist())

# %% [markdown]
# ## A point-to-point move
#
# Every joint of `planar_2r` moves by 0.2 rad along a smooth step starting at 0.2 s and
# lasting 0.6 s, at the stiffest preset. `vs.simulate` dispatches to the robot simulator;
# its result has one signal per joint (`q_1`, `theta_2`, ...). Motor PD leaves the links
# ringing on their springs; both state feedbacks damp them.

# %%
move = dict(preset=1.0, reference="step", amplitude=0.2, t0=0.2, move_duration=0.6,
            duration=2.0)
runs = {c: vs.simulate(planar, c, **move) for c in ("state-feedback", "modal", "pd")}
fig, ax = plt.subplots(figsize=(7, 3.2))
for c, r in runs.items():
    ax.plot(r["t"], r["q_2"], label=c, lw=1)
ax.plot(r["t"], r["q_d_2"], "k--", lw=0.8, label="q_d")
ax.set(xlabel="time (s)", ylabel="elbow link angle q_2 (rad)")
ax.legend()
fig.tight_layout()

for c, r in runs.items():
    tail = r["t"] >= 1.0  # the last second, after the move
    e = r["q_2"][tail] - r["q_d_2"][tail]
    print(f"{c:15s} residual link oscillation (rms, last s): {np.std(e):.1e} rad")

# %% [markdown]
# ## An impact on the arm7 elbow
#
# `impact=(joint, peak torque N m, width s)` applies a smooth torque pulse on one joint at
# `impact_time` (the paper's Fig. 17 on an arm). The state feedback returns the energy the
# impact put in faster than motor PD does: compare the kinetic energy.

# %%
hit = dict(preset=1.0, reference="hold", impact=(4, 30.0, 0.02), impact_time=0.1,
           duration=1.0)
fig, ax = plt.subplots(figsize=(7, 3.2))
for c in ("modal", "pd"):
    r = vs.simulate(arm7, c, **hit)
    ax.semilogy(r["t"], np.maximum(r["E_kin"], 1e-9), label=c, lw=1)
    late = r["E_kin"][r["t"] >= 0.6]
    print(f"{c:6s} largest kinetic energy after 0.6 s: {late.max():.1e} J")
ax.set(xlabel="time (s)", ylabel="kinetic energy (J)", ylim=(1e-7, None))
ax.legend()
fig.tight_layout()

# %% [markdown]
# ## Total-stiffness mode
#
# With `k_tot` (N m/rad per joint) every joint realises the total stiffness of (15)-(17):
# the controller's position gain and the spring in series give `k_tot`, with a mechanical
# stiffness `mech_ratio * k_tot`, the adjuster preset solved from the joint's torque every
# step; `preset` is then only the start. The adjusters move as the load changes. The
# mechanical stiffness must be one the VS-Joint can realise at its torque: with the
# default `mech_ratio` of 3, k_tot = 300 N m/rad would need 900 N m/rad, and the run stops
# at once with the reason in `error` (its signals hold what was computed).

# %%
bad = vs.simulate(planar, "state-feedback", k_tot=[300.0, 150.0], **move)
print("k_tot = 300:", bad.error)
r = vs.simulate(planar, "state-feedback", k_tot=[60.0, 30.0], **move)
fig, ax = plt.subplots(figsize=(7, 3.2))
for i in (1, 2):
    ax.plot(r["t"], r[f"sigma_{i}"], label=f"sigma_{i}")
ax.set(xlabel="time (s)", ylabel="adjuster sigma")
ax.legend()
fig.tight_layout()
err = max(abs(r[f"q_{i}"][-1] - r[f"q_d_{i}"][-1]) for i in (1, 2))
print(f"total stiffness: completed {r.completed}, final link error {err:.1e} rad")

# %% [markdown]
# ## The control rate: arm7's light wrists
#
# The paper's design places continuous poles; the controller runs every control period
# and holds its torque in between. arm7's last link is light (M_77 = 2.4e-4 kg m^2), so at
# the stiffest preset its designed poles are about one radian per 1 kHz period, and the
# sampled loop is unstable: `robot_gains` prints `sampled_damping`, the damping of the loop
# sampled at `control_rate` (default 1 kHz), beside the continuous `damping`. The
# sampling-aware design (`sampling_aware=True`; CLI `--sampling-aware`) places the sampled
# eigenvalues where the paper's targets are, and the wrist rests.

# %%
q7 = list(np.linspace(0.3, -0.2, 7))
for aware in (False, True):
    g = robot_gains(arm7, q=q7, preset=1.0, controller="modal", sampling_aware=aware)
    r = vs.simulate(arm7, "modal", preset=1.0, reference="step", q1=q7, t0=0.1,
                    move_duration=0.6, duration=3.0, sampling_aware=aware)
    tail = r["t"] >= 2.0
    print(f"sampling_aware={aware}: damping {min(g['damping']):.2f}, at 1 kHz "
          f"{min(g['sampled_damping']):.2f}; wrist peak to peak in the last second "
          f"{np.ptp(r['q_7'][tail]):.1e} rad")
