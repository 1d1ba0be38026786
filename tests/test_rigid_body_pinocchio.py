"""Rigid-body dynamics against Pinocchio (the independent oracle) at random configurations:
M (crba), h (nonLinearEffects), g (computeGeneralizedGravity), dg/dq
(computeGeneralizedGravityDerivatives) and ABA (with and without armature), for every
built-in robot and a URDF with a branch, to 1e-9 relative."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import varistiff as vs

pin = pytest.importorskip("pinocchio")

DATA = Path(__file__).resolve().parents[1] / "crates" / "varistiff-core" / "tests" / "data"
ROBOTS = [*vs.builtin_robots(), str(DATA / "branched.urdf"), str(DATA / "one_link.urdf")]
RTOL = 1e-9


class PinRobot:
    """A Pinocchio model of the same URDF, taking our q (one angle per joint, our order)."""

    def __init__(self, path: Path, names: list[str]) -> None:
        self.model = pin.buildModelFromUrdf(str(path))
        self.data = self.model.createData()
        self.joints = [self.model.joints[self.model.getJointId(n)] for n in names]
        assert self.model.nv == len(names)
        self.perm = np.array([j.idx_v for j in self.joints])

    def q(self, q: np.ndarray) -> np.ndarray:
        out = pin.neutral(self.model)
        for joint, angle in zip(self.joints, q, strict=True):
            if joint.nq == 2:  # continuous joint: (cos, sin)
                out[joint.idx_q : joint.idx_q + 2] = [np.cos(angle), np.sin(angle)]
            else:
                out[joint.idx_q] = angle
        return out

    def v(self, ours: np.ndarray) -> np.ndarray:
        out = np.zeros(self.model.nv)
        out[self.perm] = ours
        return out

    def ours(self, theirs: np.ndarray) -> np.ndarray:
        return theirs[self.perm]

    def ours_matrix(self, theirs: np.ndarray) -> np.ndarray:
        return theirs[np.ix_(self.perm, self.perm)]


def assert_rel(ours: np.ndarray, theirs: np.ndarray, what: str) -> None:
    scale = max(1.0, float(np.max(np.abs(theirs))))
    err = float(np.max(np.abs(ours - theirs))) / scale
    assert err <= RTOL, f"{what}: relative error {err:.3e}"


def cases(seed: int, n: int, count: int = 10):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rng.uniform(-np.pi, np.pi, n), rng.uniform(-3, 3, n), rng.uniform(-20, 20, n)


@pytest.fixture(params=ROBOTS, ids=lambda r: Path(r).stem)
def pair(request):
    path = vs.robot_urdf(request.param)
    body = vs.load_rigid_body(path)
    return body, PinRobot(path, body.joint_names)


def test_mass_matrix_bias_and_gravity_match_pinocchio(pair):
    body, p = pair
    for q, dq, _ in cases(1, body.n):
        qp, vp = p.q(q), p.v(dq)
        m = pin.crba(p.model, p.data, qp)
        m = np.triu(m) + np.triu(m, 1).T
        assert_rel(body.mass_matrix(q), p.ours_matrix(m), "M")
        h = pin.nonLinearEffects(p.model, p.data, qp, vp)
        assert_rel(body.nonlinear_effects(q, dq), p.ours(h), "h")
        g = pin.computeGeneralizedGravity(p.model, p.data, qp)
        assert_rel(body.gravity(q), p.ours(g), "g")


def test_rnea_matches_pinocchio(pair):
    body, p = pair
    for q, dq, ddq in cases(2, body.n):
        tau = pin.rnea(p.model, p.data, p.q(q), p.v(dq), p.v(ddq))
        assert_rel(body.rnea(q, dq, ddq), p.ours(tau), "rnea")


def test_gravity_jacobian_matches_pinocchio(pair):
    body, p = pair
    for q, _, _ in cases(3, body.n):
        # Pinocchio's derivative is with respect to its tangent space, which for our
        # one-angle joints (and its cos/sin continuous joints) is d/d(angle).
        dg = pin.computeGeneralizedGravityDerivatives(p.model, p.data, p.q(q))
        assert_rel(body.gravity_jacobian(q), p.ours_matrix(dg), "dg/dq")


def test_aba_matches_pinocchio(pair):
    body, p = pair
    for q, dq, tau in cases(4, body.n):
        ddq = pin.aba(p.model, p.data, p.q(q), p.v(dq), p.v(tau))
        assert_rel(body.aba(q, dq, tau), p.ours(ddq), "aba")


def test_aba_with_armature_matches_pinocchio(pair):
    body, p = pair
    rng = np.random.default_rng(5)
    armature = rng.uniform(0.0, 0.5, body.n)
    p.model.armature = p.v(armature)
    for q, dq, tau in cases(6, body.n):
        ddq = pin.aba(p.model, p.data, p.q(q), p.v(dq), p.v(tau))
        assert_rel(body.aba(q, dq, tau, armature), p.ours(ddq), "aba with armature")
    # and against the explicit solve with our own M and h
    q, dq, tau = next(cases(7, body.n))
    m = body.mass_matrix(q) + np.diag(armature)
    want = np.linalg.solve(m, tau - body.nonlinear_effects(q, dq))
    assert_rel(body.aba(q, dq, tau, armature), want, "aba vs solve")


def test_energies_match_pinocchio(pair):
    body, p = pair
    for q, dq, _ in cases(8, body.n, 3):
        qp, vp = p.q(q), p.v(dq)
        t = pin.computeKineticEnergy(p.model, p.data, qp, vp)
        assert abs(body.kinetic_energy(q, dq) - t) <= RTOL * max(1.0, abs(t))
        v = pin.computePotentialEnergy(p.model, p.data, qp)
        assert abs(body.potential_energy(q) - v) <= RTOL * max(1.0, abs(v))
