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
# # VSA joints in MuJoCo, against a box
#
# varistiff's MuJoCo actuator plugin `varistiff.vsa` puts a variable stiffness actuator
# (motor, nonlinear spring, stiffness adjuster, end stop) and varistiff's controllers on
# MuJoCo hinge joints. MuJoCo adds what varistiff's own arms lack: contacts. This page
# exports `planar_2r` to MJCF, runs it, swings it into a box at two presets, and
# builds the MJCF from a joint of your own. Needs `pip install 'varistiff[mujoco]'`; the
# attributes, the timestep caveat and the measurements are on the guide's *MuJoCo
# plugin* page (docs/mujoco.md).

# %%
import matplotlib.pyplot as plt
import mujoco
import numpy as np
import varistiff as vs
import varistiff.mujoco as vmj
from varistiff.mujoco import contact

vmj.load()  # registers varistiff.vsa with MuJoCo (once per process)

# %% [markdown]
# ## An exported arm
#
# `export_mjcf` writes the robot's URDF links (exactly: MuJoCo's M(q) is varistiff's to
# 1e-15), a capsule per link that can touch things, RK4 at 1e-4 s, and one plugin
# actuator per joint. The plugin runs the state feedback (12) at 1 kHz on a smooth step
# from 0.5 s; `data.act` holds each motor's [phi, dtheta].

# %%
xml = vmj.export_mjcf(
    "planar_2r", joints="qa_joint", controller="state-feedback", reference="step",
    q1=[0.4, -0.3],
)
m = mujoco.MjModel.from_xml_string(xml)
d = mujoco.MjData(m)
t, q = [], []
for _ in range(1500):  # 1.5 s in 1 ms chunks of ten RK4 steps
    mujoco.mj_step(m, d, nstep=10)
    t.append(d.time)
    q.append(d.qpos.copy())
q = np.array(q)
plt.plot(t, q)
plt.xlabel("t (s)")
plt.ylabel("link angle q (rad)")
plt.legend(["joint 1", "joint 2"])
print(f"link angles at {d.time:.1f} s: {np.round(d.qpos, 4)}")

# %% [markdown]
# ## Through a box, stiff and soft
#
# `varistiff.mujoco.contact` swings the first joint from 0 to 0.6 rad into a fixed box
# that the tip reaches at about 0.36 rad (`varistiff mujoco contact` runs every
# controller and writes the report, a plot and a rendered frame). Under the state
# feedback the soft preset lowers the impulse on the box; the first peak is the link's own
# inertia stopping, the same at both presets.

# %%
for preset in (1.0, 0.1):
    case, _ = contact.run_case("state-feedback", preset, "qa_joint", duration=1.05)
    print(
        f"preset {preset:g}: first contact at {case.first_contact:.3f} s, peak "
        f"{case.peak_force:.0f} N, impulse over 0.3 s {case.impulse:.2f} N s"
    )

# %% [markdown]
# ## A joint of your own
#
# The plugin reads no files: a joint file (or any `vs.Joint`, e.g. one from
# `varistiff identify`) goes into the MJCF as numbers, the attributes `element`,
# `element_params`, `inertias` and `tau_theta_max`. Here a quasi-antagonistic joint
# with stiffer springs than `qa_joint`'s.

# %%
element = vs.ElasticElement.quasi_antagonistic(20.0, 8.0, 0.0, 0.3, 0.2)
mine = vs.Joint(element, 0.5, 0.5, tau_theta_max=100.0, name="stiffer_qa")
print(vmj.joint_config([mine, mine]))
arm = vs.robot("planar_2r", joints=[mine, mine])
m = mujoco.MjModel.from_xml_string(
    vmj.export_mjcf(arm, controller="pd", reference="step", q1=[0.4, -0.3])
)
d = mujoco.MjData(m)
mujoco.mj_step(m, d, nstep=10000)
print(f"motor PD, own joint, at {d.time:.1f} s: q = {np.round(d.qpos, 3)}")
