//! [`rnea`](super::rnea) at two configurations together, each close to the base of the
//! near kinematics (the points q_d -+ eps of the controller's central differences of
//! tau_d): the world poses by angle addition as in `update_world_near`, then the same
//! Newton-Euler recursion, with every quantity held for both configurations side by side
//! (`P2`), so that each arithmetic operation serves both (two f64 lanes, which the
//! compiler packs into one SIMD register) and the body constants are read once. Equal to
//! two `world_kinematics_near` + `rnea` calls to rounding; leaves the workspace's pose
//! (and its cache) untouched.

use super::data::RigidBodyData;
use super::kinematics::{
    check_data, check_len, ensure_trig_base, gravity_vec, small_sin_cos, NEAR_ANGLE,
};
use super::model::RigidBodyModel;
use super::spatial::V3;
use crate::error::Result;
use std::ops::{Add, Mul, Sub};

/// One scalar for each of the two configurations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct P2([f64; 2]);

impl P2 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        P2([x, x])
    }
}

impl Add for P2 {
    type Output = P2;
    #[inline(always)]
    fn add(self, o: P2) -> P2 {
        P2([self.0[0] + o.0[0], self.0[1] + o.0[1]])
    }
}

impl Sub for P2 {
    type Output = P2;
    #[inline(always)]
    fn sub(self, o: P2) -> P2 {
        P2([self.0[0] - o.0[0], self.0[1] - o.0[1]])
    }
}

impl Mul for P2 {
    type Output = P2;
    #[inline(always)]
    fn mul(self, o: P2) -> P2 {
        P2([self.0[0] * o.0[0], self.0[1] * o.0[1]])
    }
}

/// A 3-vector for each of the two configurations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct W3([P2; 3]);

impl W3 {
    #[inline(always)]
    fn splat(v: &V3) -> Self {
        W3([P2::splat(v[0]), P2::splat(v[1]), P2::splat(v[2])])
    }
    #[inline(always)]
    fn add(&self, o: &W3) -> W3 {
        W3([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
    #[inline(always)]
    fn scale(&self, s: P2) -> W3 {
        W3([self.0[0] * s, self.0[1] * s, self.0[2] * s])
    }
    #[inline(always)]
    fn scale_f(&self, s: f64) -> W3 {
        self.scale(P2::splat(s))
    }
    #[inline(always)]
    fn dot(&self, o: &W3) -> P2 {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }
    #[inline(always)]
    fn cross(&self, o: &W3) -> W3 {
        let (a, b) = (&self.0, &o.0);
        W3([
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ])
    }
}

/// A 3x3 matrix (rows) for each of the two configurations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct R3([W3; 3]);

impl R3 {
    /// `self * v` for a constant v.
    #[inline(always)]
    fn mul_const(&self, v: &V3) -> W3 {
        let row =
            |r: &W3| r.0[0] * P2::splat(v[0]) + r.0[1] * P2::splat(v[1]) + r.0[2] * P2::splat(v[2]);
        W3([row(&self.0[0]), row(&self.0[1]), row(&self.0[2])])
    }
    /// `self * l`.
    #[inline(always)]
    fn mul(&self, l: &R3) -> R3 {
        let row = |r: &W3| {
            let mut out = [P2::default(); 3];
            for (k, o) in out.iter_mut().enumerate() {
                *o = r.0[0] * l.0[0].0[k] + r.0[1] * l.0[1].0[k] + r.0[2] * l.0[2].0[k];
            }
            W3(out)
        };
        R3([row(&self.0[0]), row(&self.0[1]), row(&self.0[2])])
    }
}

/// Per body, both configurations: world rotation and origin, the motion subspace
/// (z, p x z), velocity, acceleration (angular, linear at the world origin) and the net
/// force (moment about the world origin, force).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct PairBody {
    rot: R3,
    pos: W3,
    s: [W3; 2],
    v: [W3; 2],
    a: [W3; 2],
    f: [W3; 2],
}

/// sin and cos of joint i at `qi`: by angle addition from the workspace's base when it
/// holds one for this model and qi is within [`NEAR_ANGLE`] of it, else `sin_cos`.
#[inline(always)]
fn joint_sin_cos(d: &RigidBodyData, base: bool, i: usize, qi: f64) -> (f64, f64) {
    let e = qi - d.trig_q[i];
    if base && e.abs() <= NEAR_ANGLE {
        let (se, ce) = small_sin_cos(e);
        let (sb, cb) = (d.sin_q[i], d.cos_q[i]);
        (sb * ce + cb * se, cb * ce - sb * se)
    } else {
        qi.sin_cos()
    }
}

/// `tau[k] = M(q[k]) ddq[k] + C(q[k], dq[k]) dq[k] + g(q[k])` (N m) for k = 0, 1, with the
/// poses of `q[k]` by angle addition from the last full evaluation of the world kinematics
/// in `d` where `q[k]` is within 1e-2 rad of it, joint by joint (as
/// [`world_kinematics_near`](super::world_kinematics_near)). Equal to
/// `world_kinematics_near` and [`rnea`](super::rnea) at each `q[k]` to rounding; `d`'s pose
/// is left as it was. Slices of length nv; fails only on a length mismatch;
/// allocation-free.
pub fn rnea_near_pair(
    m: &RigidBodyModel,
    d: &mut RigidBodyData,
    q: [&[f64]; 2],
    dq: [&[f64]; 2],
    ddq: [&[f64]; 2],
    tau: [&mut [f64]; 2],
) -> Result<()> {
    let n = m.nv();
    check_data(m, d)?;
    for k in 0..2 {
        check_len("len(q)", q[k].len(), n)?;
        check_len("len(dq)", dq[k].len(), n)?;
        check_len("len(ddq)", ddq[k].len(), n)?;
        check_len("len(tau)", tau[k].len(), n)?;
    }
    // the base: the last full evaluation, or else the pose `d` holds
    ensure_trig_base(m, d);
    let base = d.trig_key == Some(m.instance.0);
    let a0 = [W3::default(), W3::splat(&-gravity_vec(m))];
    let both = |x: [&[f64]; 2], i: usize| P2([x[0][i], x[1][i]]);
    for (i, b) in m.bodies.iter().enumerate() {
        let (s0, c0) = joint_sin_cos(d, base, i, q[0][i]);
        let (s1, c1) = joint_sin_cos(d, base, i, q[1][i]);
        let (s, omc) = (P2([s0, s1]), P2([1.0 - c0, 1.0 - c1]));
        // joint rotation in the parent frame: rot_tree + tk sin q + tk2 (1 - cos q)
        let entry = |r: usize, c: usize| {
            P2::splat(b.rot_tree[(r, c)])
                + P2::splat(b.tk[(r, c)]) * s
                + P2::splat(b.tk2[(r, c)]) * omc
        };
        let row = |r: usize| W3([entry(r, 0), entry(r, 1), entry(r, 2)]);
        let local = R3([row(0), row(1), row(2)]);
        let (rot, pos, z, vp, ap) = match b.parent {
            Some(p) => {
                let pb = &d.pair[p];
                (
                    pb.rot.mul(&local),
                    pb.pos.add(&pb.rot.mul_const(&b.x_tree.r)),
                    pb.rot.mul_const(&b.t_axis),
                    pb.v,
                    pb.a,
                )
            }
            None => (
                local,
                W3::splat(&b.x_tree.r),
                W3::splat(&b.t_axis),
                [W3::default(); 2],
                a0,
            ),
        };
        let sv = pos.cross(&z);
        let (qd, qdd) = (both(dq, i), both(ddq, i));
        // v = v_p + S dq, a = a_p + v x (S dq) + S ddq
        let vj = [z.scale(qd), sv.scale(qd)];
        let v = [vp[0].add(&vj[0]), vp[1].add(&vj[1])];
        let a = [
            ap[0].add(&v[0].cross(&vj[0])).add(&z.scale(qdd)),
            ap[1]
                .add(&v[0].cross(&vj[1]).add(&v[1].cross(&vj[0])))
                .add(&sv.scale(qdd)),
        ];
        // net force about the centre of mass, as `rnea`'s body_force
        let c = pos.add(&rot.mul_const(&b.com));
        let (w1, w2) = (rot.mul_const(&b.i_aniso[0]), rot.mul_const(&b.i_aniso[1]));
        let i_c = |x: &W3| {
            x.scale_f(b.i_min)
                .add(&w1.scale(w1.dot(x)))
                .add(&w2.scale(w2.dot(x)))
        };
        let v_c = v[1].add(&v[0].cross(&c));
        let a_c = a[1].add(&a[0].cross(&c)).add(&v[0].cross(&v_c));
        let f = a_c.scale_f(b.mass);
        let nc = i_c(&a[0]).add(&v[0].cross(&i_c(&v[0]))).add(&c.cross(&f));
        d.pair[i] = PairBody {
            rot,
            pos,
            s: [z, sv],
            v,
            a,
            f: [nc, f],
        };
    }
    let [t0, t1] = tau;
    for i in (0..n).rev() {
        let pb = d.pair[i];
        let t = pb.s[0].dot(&pb.f[0]) + pb.s[1].dot(&pb.f[1]);
        (t0[i], t1[i]) = (t.0[0], t.0[1]);
        if let Some(p) = m.bodies[i].parent {
            let acc = &mut d.pair[p].f;
            acc[0] = acc[0].add(&pb.f[0]);
            acc[1] = acc[1].add(&pb.f[1]);
        }
    }
    Ok(())
}
