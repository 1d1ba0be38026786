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
# # The paper in ten minutes
#
# Albu-Schaeffer et al., *Dynamic Modelling and Control of Variable Stiffness Actuators*,
# in the order of its argument, each step run with varistiff. The whole reproduction
# (every simulated figure, `summary.json`, `report.html`) is one command,
# `varistiff reproduce --out DIR`; here we run a few figures of it.
#
# ## 1. The model
#
# Motor angle `theta`, link angle `q`, deflection `phi = theta - q`, preset `sigma`. The
# spring gives `tau(phi, sigma)` and `k_phi = dtau/dphi`. The reduced model (6)-(7):
#
# `J_theta theta'' + tau(phi, sigma) = tau_theta`, `J_q q'' = tau(phi, sigma) + tau_ext`.
#
# The VS-Joint's cam gives a *progressive* spring: the stiffness rises with the
# deflection (Fig. 8), and within a band set by the preset at a given torque.

# %%
import varistiff as vs
from varistiff.paper import scenarios, static

for outcome in static.fig8_9():
    print(outcome.name, {k: round(v, 3) for k, v in outcome.metrics.items()
                         if isinstance(v, float)})
fig8 = static.fig8_9()[0].figures
next(iter(fig8.values()))

# %% [markdown]
# ## 2. The controller
#
# Linearised about a rest point with `K = k_phi`, the joint is a two-mass oscillator
# (8)-(9). The state feedback (12),
# `tau_theta = kp (theta_d - theta) - kd theta' - kt tau - ks tau'` plus the
# feed-forward (11), (13), places both pole pairs of the closed loop with a damping target
# (14). Because `K` changes with the deflection and the preset, the gains are re-designed
# at every control step (gain scheduling). The gains at a preset:

# %%
from varistiff.model.control import design_gains  # noqa: E402

j = vs.joint("vs_joint")
for frac in (1.0, 0.1):
    g = design_gains(j, preset=frac)
    print(f"preset {frac:4.0%}: k_phi = {g.k_phi:7.1f} N m/rad, kp = {g.kp:8.1f}, "
          f"kd = {g.kd:6.2f}, kt = {g.kt:5.2f}, ks = {g.ks:.4f}, damping = "
          f"{[round(d, 3) for d in g.damping]}")

# %% [markdown]
# ## 3. Fig. 12: damped at any stiffness
#
# The VS-Joint released from 95 % of its deflection limit, then a 0.5 rad step, at the
# 100 % and the 10 % preset. The paper's claims are checked on the metrics.

# %%
fig12 = scenarios.fig12_13("vs_joint", "fig12")
for c in fig12.claims:
    print("reproduced" if c.reproduced else "NOT reproduced", "|", c.text, "|", c.measured)
assert all(c.reproduced for c in fig12.claims)
next(iter(fig12.figures.values()))

# %% [markdown]
# ## 4. Fig. 17: a hard impact
#
# A 40 N m, 10 ms torque pulse hits the QA-Joint's link. A motor PD leaves the link
# ringing; the state feedback damps the spring's energy out several times faster.

# %%
fig17 = scenarios.fig17()
for c in fig17.claims:
    print("reproduced" if c.reproduced else "NOT reproduced", "|", c.text, "|", c.measured)
assert all(c.reproduced for c in fig17.claims)
next(iter(fig17.figures.values()))

# %% [markdown]
# ## 5. The rest
#
# `varistiff reproduce --out DIR` runs Figs. 8-17 and the arm section, and writes the
# report; `docs/reproduce.md` lists every claim and its margin, and where the paper's
# printed equations (17), (22), (23) needed correcting.
