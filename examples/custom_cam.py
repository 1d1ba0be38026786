"""A custom cam profile from samples (a spline through them), in a joint of your own."""

import numpy as np
import varistiff as vs

phi = np.linspace(0.0, 0.3, 13)
lift = 0.02 * phi**2 + 0.3 * phi**4  # m, any smooth, even, non-decreasing lift
element = vs.ElasticElement.cam_roller_spline(50_000.0, phi, lift, 0.002, 0.03, 0.25)
# or from a Python function, sampled once into a spline (the fast path stays data):
same = vs.ElasticElement.cam_roller_from_function(
    50_000.0, lambda x: 0.02 * x**2 + 0.3 * x**4, 0.002, 0.03, 0.25
)
joint = vs.Joint(element, j_theta=0.5, j_q=0.5, tau_theta_max=100.0, name="my_cam_joint")
r = vs.simulate(joint, reference=vs.Step(0.0, 0.3, 0.5, 0.5), duration=2.0)
print(joint.params())
print("final link angle:", r.q[-1], "stiffness range in the run:", r.k_phi.min(), r.k_phi.max())
