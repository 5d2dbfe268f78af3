//! Poses as the interfaces write them.
//!
//! - KUKA: `X Y Z` in mm and `A B C` in degrees, the rotation
//!   `Rz(A) · Ry(B) · Rx(C)` (KUKA's ZYX Euler angles).
//! - ABB EGM: `x y z` in mm and the unit quaternion `u0 u1 u2 u3` (`u0` the
//!   scalar part).
//!
//! Inside forcectl poses are [`Isometry3`] in metres.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

/// Metres per millimetre.
pub const MM: f64 = 1e-3;

/// `[X, Y, Z, A, B, C]` (mm, deg) of `pose`.
pub fn to_xyzabc(pose: &Isometry3<f64>) -> [f64; 6] {
    let t = pose.translation.vector / MM;
    let (c, b, a) = pose.rotation.euler_angles();
    [t.x, t.y, t.z, a.to_degrees(), b.to_degrees(), c.to_degrees()]
}

/// The pose of `[X, Y, Z, A, B, C]` (mm, deg).
pub fn from_xyzabc(v: &[f64; 6]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(v[0] * MM, v[1] * MM, v[2] * MM),
        UnitQuaternion::from_euler_angles(v[5].to_radians(), v[4].to_radians(), v[3].to_radians()),
    )
}

/// `([x, y, z] mm, [u0, u1, u2, u3])` of `pose`.
pub fn to_egm(pose: &Isometry3<f64>) -> ([f64; 3], [f64; 4]) {
    let t = pose.translation.vector / MM;
    let q = pose.rotation.quaternion();
    ([t.x, t.y, t.z], [q.w, q.i, q.j, q.k])
}

/// The pose of `pos` (mm) and the quaternion `u` (`u0` scalar; normalised
/// here). `None` if the quaternion has no direction (zero or not finite).
pub fn from_egm(pos: &[f64; 3], u: &[f64; 4]) -> Option<Isometry3<f64>> {
    let q = Quaternion::new(u[0], u[1], u[2], u[3]);
    let n = q.norm();
    if !(n.is_finite() && n > 1e-9 && pos.iter().all(|v| v.is_finite())) {
        return None;
    }
    Some(Isometry3::from_parts(
        Translation3::new(pos[0] * MM, pos[1] * MM, pos[2] * MM),
        UnitQuaternion::new_unchecked(q / n),
    ))
}

/// The step from `from` to `to` in the base frame: the translation
/// `to.t − from.t` (m) and the rotation vector of `to.R · from.Rᵀ` (rad).
pub fn base_step(from: &Isometry3<f64>, to: &Isometry3<f64>) -> ([f64; 3], [f64; 3]) {
    let dt = to.translation.vector - from.translation.vector;
    let dr = (to.rotation * from.rotation.inverse()).scaled_axis();
    ([dt.x, dt.y, dt.z], [dr.x, dr.y, dr.z])
}

/// `from` moved by a base-frame step (see [`base_step`]).
pub fn apply_base_step(from: &Isometry3<f64>, dt: &[f64; 3], dr: &[f64; 3]) -> Isometry3<f64> {
    let r = UnitQuaternion::from_scaled_axis(nalgebra::Vector3::new(dr[0], dr[1], dr[2]));
    Isometry3::from_parts(
        Translation3::from(from.translation.vector + nalgebra::Vector3::new(dt[0], dt[1], dt[2])),
        r * from.rotation,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: &Isometry3<f64>, b: &Isometry3<f64>) -> bool {
        (a.translation.vector - b.translation.vector).norm() < 1e-12 && a.rotation.angle_to(&b.rotation) < 1e-9
    }

    #[test]
    fn kuka_abc_is_zyx() {
        // A = 90°: x turns into y.
        let p = from_xyzabc(&[0.0, 0.0, 0.0, 90.0, 0.0, 0.0]);
        let x = p.rotation * nalgebra::Vector3::x();
        assert!((x - nalgebra::Vector3::y()).norm() < 1e-12);
        // C = 90°: y turns into z.
        let p = from_xyzabc(&[0.0, 0.0, 0.0, 0.0, 0.0, 90.0]);
        let y = p.rotation * nalgebra::Vector3::y();
        assert!((y - nalgebra::Vector3::z()).norm() < 1e-12);
    }

    proptest! {
        #[test]
        fn xyzabc_round_trips(x in -2e3..2e3f64, y in -2e3..2e3f64, z in -2e3..2e3f64,
                              a in -179.0..179.0f64, b in -89.0..89.0f64, c in -179.0..179.0f64) {
            let p = from_xyzabc(&[x, y, z, a, b, c]);
            prop_assert!(close(&from_xyzabc(&to_xyzabc(&p)), &p));
        }

        #[test]
        fn egm_round_trips(x in -2e3..2e3f64, r in -3.1..3.1f64, p in -1.5..1.5f64, w in -3.1..3.1f64) {
            let pose = Isometry3::from_parts(Translation3::new(x * MM, 0.1, -0.2),
                UnitQuaternion::from_euler_angles(r, p, w));
            let (t, q) = to_egm(&pose);
            prop_assert!(close(&from_egm(&t, &q).unwrap(), &pose));
        }

        #[test]
        fn base_steps_compose(dx in -0.01..0.01f64, rz in -0.05..0.05f64, ry in -0.05..0.05f64) {
            let from = from_xyzabc(&[500.0, 100.0, 800.0, 30.0, -20.0, 170.0]);
            let to = apply_base_step(&from, &[dx, 0.002, -dx], &[0.0, ry, rz]);
            let (t, r) = base_step(&from, &to);
            prop_assert!(close(&apply_base_step(&from, &t, &r), &to));
        }
    }
}
