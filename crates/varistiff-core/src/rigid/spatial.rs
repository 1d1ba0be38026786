//! Small 6D spatial algebra (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2),
//! on nalgebra's stack-allocated 3-vectors and 3x3 matrices: nothing here allocates.
//!
//! Conventions: a motion vector is (angular w, linear v) and a force vector (moment n,
//! force f), both at the origin of the frame they are expressed in. A [`Transform`] maps
//! coordinates of the parent frame to the child frame: `E` rotates parent coordinates into
//! child coordinates and `r` is the child origin in parent coordinates.

use nalgebra::{Matrix3, Vector3};

/// A 3-vector of f64 (stack-allocated).
pub type V3 = Vector3<f64>;
/// A 3x3 matrix of f64 (stack-allocated).
pub type M3 = Matrix3<f64>;

/// The cross-product matrix `[a]x`, with `[a]x b = a x b`.
#[inline]
pub fn skew(a: &V3) -> M3 {
    M3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation by `angle` (rad) about the unit vector `axis` (Rodrigues): a frame rotated by
/// `angle` has its axes as the columns of the result.
#[inline]
pub fn axis_angle(axis: &V3, angle: f64) -> M3 {
    let (s, c) = angle.sin_cos();
    let k = skew(axis);
    M3::identity() + k * s + k * k * (1.0 - c)
}

/// Rotation matrix of URDF roll-pitch-yaw angles: R = Rz(yaw) Ry(pitch) Rx(roll).
pub fn rpy(roll: f64, pitch: f64, yaw: f64) -> M3 {
    axis_angle(&V3::z(), yaw) * axis_angle(&V3::y(), pitch) * axis_angle(&V3::x(), roll)
}

/// A spatial motion vector (velocity or acceleration).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Angular part (rad/s, or rad/s^2 for an acceleration).
    pub w: V3,
    /// Linear part at the frame origin (m/s, or m/s^2).
    pub v: V3,
}

/// A spatial force vector.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Moment about the frame origin (N m).
    pub n: V3,
    /// Force (N).
    pub f: V3,
}

impl Motion {
    /// The zero motion.
    pub const ZERO: Motion = Motion {
        w: V3::new(0.0, 0.0, 0.0),
        v: V3::new(0.0, 0.0, 0.0),
    };

    /// Motion cross product `self x m` (Featherstone's crm).
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            w: self.w.cross(&m.w),
            v: self.w.cross(&m.v) + self.v.cross(&m.w),
        }
    }

    /// Force cross product `self x* f` (Featherstone's crf).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
            f: self.w.cross(&f.f),
        }
    }

    /// Power pairing `self . f`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }

    /// The sum `self + o`.
    #[inline]
    pub fn add(&self, o: &Motion) -> Motion {
        Motion {
            w: self.w + o.w,
            v: self.v + o.v,
        }
    }

    /// `self` times the scalar `s`.
    #[inline]
    pub fn scale(&self, s: f64) -> Motion {
        Motion {
            w: self.w * s,
            v: self.v * s,
        }
    }
}

impl Force {
    /// The zero force.
    pub const ZERO: Force = Force {
        n: V3::new(0.0, 0.0, 0.0),
        f: V3::new(0.0, 0.0, 0.0),
    };

    /// The sum `self + o`.
    #[inline]
    pub fn add(&self, o: &Force) -> Force {
        Force {
            n: self.n + o.n,
            f: self.f + o.f,
        }
    }

    /// The difference `self - o`.
    #[inline]
    pub fn sub(&self, o: &Force) -> Force {
        Force {
            n: self.n - o.n,
            f: self.f - o.f,
        }
    }

    /// `self` times the scalar `s`.
    #[inline]
    pub fn scale(&self, s: f64) -> Force {
        Force {
            n: self.n * s,
            f: self.f * s,
        }
    }
}

/// A Plücker coordinate transform from a parent frame to a child frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Rotates parent coordinates into child coordinates.
    pub e: M3,
    /// Child origin, in parent coordinates (m).
    pub r: V3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform::IDENTITY
    }
}

impl Transform {
    /// The identity transform (same frame).
    pub const IDENTITY: Transform = Transform {
        e: M3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        r: V3::new(0.0, 0.0, 0.0),
    };

    /// The transform to a child frame whose origin is at `r` and whose axes are the
    /// columns of `rot`, both in parent coordinates.
    #[inline]
    pub fn from_pose(rot: &M3, r: &V3) -> Transform {
        Transform {
            e: rot.transpose(),
            r: *r,
        }
    }

    /// `self` followed by `child`: parent -> self's frame -> child's frame.
    #[inline]
    pub fn then(&self, child: &Transform) -> Transform {
        Transform {
            e: child.e * self.e,
            r: self.r + self.e.transpose() * child.r,
        }
    }

    /// A parent motion in child coordinates: X m.
    #[inline]
    pub fn motion(&self, m: &Motion) -> Motion {
        Motion {
            w: self.e * m.w,
            v: self.e * (m.v - self.r.cross(&m.w)),
        }
    }

    /// A child force in parent coordinates: X^T f.
    #[inline]
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let ff = self.e.tr_mul(&f.f);
        Force {
            n: self.e.tr_mul(&f.n) + self.r.cross(&ff),
            f: ff,
        }
    }

    /// A child (articulated or rigid) inertia in parent coordinates: X^T I X.
    #[inline]
    pub fn inertia_to_parent(&self, i: &Inertia6) -> Inertia6 {
        let et = self.e.transpose();
        let a = et * i.a * self.e;
        let b = et * i.b * self.e;
        let c = et * i.c * self.e;
        let rx = skew(&self.r);
        let rxc = rx * c;
        Inertia6 {
            a: a + rx * b.transpose() - b * rx - rxc * rx,
            b: b + rxc,
            c,
        }
    }
}

/// A rigid body's spatial inertia in compact form: mass `m` (kg), first moment `h = m c`
/// (kg m) and rotational inertia `a` about the frame origin (kg m^2, symmetric). It is the
/// [`Inertia6`] with `B = [h]x` and `C = m 1`; products with it skip those blocks' zeros.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInertia {
    /// Mass (kg).
    pub m: f64,
    /// First moment m c about the frame origin (kg m).
    pub h: V3,
    /// Rotational inertia about the frame origin (kg m^2).
    pub a: M3,
}

impl RigidInertia {
    /// The zero inertia.
    pub const ZERO: RigidInertia = RigidInertia {
        m: 0.0,
        h: V3::new(0.0, 0.0, 0.0),
        a: M3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// I m: `n = A w + h x v`, `f = w x h + m v` (= `[h]x' w + m v`).
    #[inline]
    pub fn mul(&self, m: &Motion) -> Force {
        Force {
            n: self.a * m.w + self.h.cross(&m.v),
            f: m.w.cross(&self.h) + m.v * self.m,
        }
    }

    /// The same inertia as a general [`Inertia6`].
    #[inline]
    pub fn to_inertia6(&self) -> Inertia6 {
        Inertia6 {
            a: self.a,
            b: skew(&self.h),
            c: M3::from_diagonal_element(self.m),
        }
    }
}

/// A symmetric 6x6 spatial inertia [[A, B], [B', C]] acting on (w, v): n = A w + B v,
/// f = B' w + C v. A rigid body has A = inertia about the frame origin, B = [m c]x,
/// C = m 1; an articulated-body inertia is a general symmetric positive semi-definite one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia6 {
    /// Rotational block A (kg m^2).
    pub a: M3,
    /// Coupling block B (kg m).
    pub b: M3,
    /// Translational block C (kg).
    pub c: M3,
}

impl Default for Inertia6 {
    fn default() -> Self {
        Inertia6::ZERO
    }
}

impl Inertia6 {
    /// The zero inertia.
    pub const ZERO: Inertia6 = Inertia6 {
        a: M3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        b: M3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        c: M3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// The rigid-body inertia of mass `m` (kg) with first moment `h = m c` (kg m) and
    /// rotational inertia `i_origin` about the frame origin (kg m^2).
    pub fn rigid(m: f64, h: &V3, i_origin: &M3) -> Inertia6 {
        Inertia6 {
            a: *i_origin,
            b: skew(h),
            c: M3::identity() * m,
        }
    }

    /// I m.
    #[inline]
    pub fn mul(&self, m: &Motion) -> Force {
        Force {
            n: self.a * m.w + self.b * m.v,
            f: self.b.tr_mul(&m.w) + self.c * m.v,
        }
    }

    /// The sum `self + o` (inertias of rigidly joined bodies add).
    #[inline]
    pub fn add(&self, o: &Inertia6) -> Inertia6 {
        Inertia6 {
            a: self.a + o.a,
            b: self.b + o.b,
            c: self.c + o.c,
        }
    }

    /// `self += child - u u' inv_d`: adds a child's articulated inertia with its joint's
    /// rank-one term removed, in place (ABA pass 2).
    #[inline]
    pub fn add_articulated(&mut self, child: &Inertia6, u: &Force, inv_d: f64) {
        let (un, uf) = (u.n * inv_d, u.f * inv_d);
        self.a += child.a - un * u.n.transpose();
        self.b += child.b - un * u.f.transpose();
        self.c += child.c - uf * u.f.transpose();
    }

    /// `self - u u' / d`, for a force-like column u = (un, uf).
    #[inline]
    pub fn sub_rank1(&self, u: &Force, inv_d: f64) -> Inertia6 {
        Inertia6 {
            a: self.a - (u.n * u.n.transpose()) * inv_d,
            b: self.b - (u.n * u.f.transpose()) * inv_d,
            c: self.c - (u.f * u.f.transpose()) * inv_d,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn transform() -> Transform {
        Transform::from_pose(&rpy(0.3, -0.7, 1.1), &V3::new(0.2, -0.4, 0.5))
    }

    fn motion() -> Motion {
        Motion {
            w: V3::new(0.3, -1.2, 0.8),
            v: V3::new(-0.5, 0.4, 2.0),
        }
    }

    #[test]
    fn inertia_transform_is_consistent_with_motion_and_force_transforms() {
        // (X' I X) v = X' (I (X v)) for every v.
        let x = transform();
        let i = Inertia6::rigid(
            2.0,
            &V3::new(0.1, 0.2, -0.3),
            &M3::new(0.5, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.3),
        );
        let v = motion();
        let lhs = x.inertia_to_parent(&i).mul(&v);
        let rhs = x.force_to_parent(&i.mul(&x.motion(&v)));
        assert!((lhs.n - rhs.n).norm() < 1e-14 && (lhs.f - rhs.f).norm() < 1e-14);
        // and the rank-one update in place equals the explicit one
        let u = Force {
            n: V3::new(0.2, 0.1, -0.3),
            f: V3::new(0.4, -0.2, 0.1),
        };
        let mut acc = i;
        acc.add_articulated(&i, &u, 0.5);
        let want = i.add(&i.sub_rank1(&u, 0.5));
        assert!(
            (acc.a - want.a).norm() + (acc.b - want.b).norm() + (acc.c - want.c).norm() < 1e-15
        );
    }

    #[test]
    fn power_is_invariant_under_transforms() {
        // v_child . f_child = v_parent . (X' f_child) for v_child = X v_parent.
        let x = transform();
        let vp = motion();
        let fc = Force {
            n: V3::new(1.0, -2.0, 0.5),
            f: V3::new(0.3, 0.7, -1.1),
        };
        let p1 = x.motion(&vp).dot(&fc);
        let p2 = vp.dot(&x.force_to_parent(&fc));
        assert!((p1 - p2).abs() < 1e-14);
        // composition: (A then B) v = B (A v)
        let b = Transform::from_pose(&rpy(-0.2, 0.5, 0.1), &V3::new(0.0, 0.3, -0.2));
        let ab = x.then(&b).motion(&vp);
        let seq = b.motion(&x.motion(&vp));
        assert!((ab.w - seq.w).norm() < 1e-14 && (ab.v - seq.v).norm() < 1e-14);
    }

    #[test]
    fn rpy_is_rz_ry_rx() {
        let r = rpy(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        assert!((r * V3::x() - V3::y()).norm() < 1e-15);
        let r = rpy(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        assert!((r * V3::y() - V3::z()).norm() < 1e-15);
    }
}
