"""From a test-bench CSV to a joint file to a simulation (docs/identify.md).

1. A bench run: slow loading/unloading loops of a VS-Joint whose compliance mechanism
   has friction, measured by a torque sensor with 0.1 % noise -> bench.csv.
2. identify: the element kind is picked by BIC, the cam lift spline, the spring rate and
   the friction are fitted -> identified.toml (+ fit.png).
3. The joint file drives a simulation, and serves as the controller's joint model: its
   torque estimate from the deflection replaces a torque sensor.
4. A cam designed for a wanted torque curve -> designed.toml, simulated as well.

Usage: python examples/identify_joint.py [OUTPUT_DIR]
"""

import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import varistiff as vs
from varistiff.identification.loops import loop_rate, simulate_loops

out = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="identify_"))
out.mkdir(parents=True, exist_ok=True)

# 1. the bench (here simulated; a real bench writes the same columns)
truth = vs.joint("vs_joint")
el = truth.element
sigmas = [el.sigma_from_fraction(f) for f in (0.2, 0.5, 0.9)]
peak = float(el.torque(0.85 * el.phi_limit(sigmas[1]), sigmas[1]))
v_s = 0.02 * 0.35 * min(el.phi_limit(s) for s in sigmas) * min(loop_rate(truth, s) for s in sigmas)
tau_f = 0.005 * peak
bench = simulate_loops(truth, sigmas, tau_f_phi=tau_f, v_s=v_s, noise=0.001 * peak, every=20)
bench.to_csv(out / "bench.csv", index=False)

# 2. identification
res = vs.identify(out / "bench.csv", element="auto", v_s=v_s)
print(res.report())
res.plot(out / "fit.png")
res.joint(inertias_from="vs_joint", name="identified_vs_joint").save(out / "identified.toml")
print(f"friction: true tau_f = {tau_f:.4g} N m, identified {res.friction['tau_f_phi']:.4g} N m")

# 3. the joint file in a simulation, and as the controller's model (torque from deflection)
ident = vs.Joint.from_file(out / "identified.toml")
step = vs.Step(0.0, 0.3, 0.2, 0.3)
sim_ident = vs.simulate(ident, reference=step, duration=1.5, preset=0.5,
                        dissipation=ident.dissipation)
sim_true = vs.simulate(truth, reference=step, duration=1.5, preset=0.5,
                       dissipation=vs.Dissipation(tau_f_phi=tau_f, v_s=v_s))
sigma = el.sigma_from_fraction(0.5)
sim_model = vs.simulate(truth, reference=step, duration=1.5, sigma=sigma, controller_joint=ident,
                        dissipation=vs.Dissipation(tau_f_phi=tau_f, v_s=v_s))
print(f"final q: identified plant {sim_ident.q[-1]:.5f}, true plant {sim_true.q[-1]:.5f}, "
      f"true plant with the identified controller model {sim_model.q[-1]:.5f} rad")

# 4. a cam for a wanted characteristic (a QA-like exponential hardening), then simulated
phi = np.linspace(0.0, 0.2, 41)
pd.DataFrame({"phi": phi, "tau": 60.0 * np.sinh(6.0 * phi)}).to_csv(out / "target.csv",
                                                                     index=False)
cam = vs.design_cam(out / "target.csv", spring_rate=1e5)
cam.joint("vs_joint").save(out / "designed.toml")
designed = vs.Joint.from_file(out / "designed.toml")
err = np.max(np.abs(designed.element.torque(phi[1:], cam.preload) / (60.0 * np.sinh(6.0 * phi[1:]))
                    - 1.0))
sim_cam = vs.simulate(designed, reference=step, duration=1.5, sigma=cam.preload)
print(f"designed cam: preload {cam.preload:.4g} m, max relative torque error {err:.2e}, "
      f"final q {sim_cam.q[-1]:.5f} rad")
print(f"files in {out}")
