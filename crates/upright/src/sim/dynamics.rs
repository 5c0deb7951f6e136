//! The equation of motion and the ground reaction: the physics, in one place.
//!
//! Equation numbers refer to `docs/model.md`.

use crate::model::passenger::Passenger;
use crate::model::units::GRAVITY_MPS2;
use crate::sim::real::Real;

/// Constants of the pendulum, computed once per simulation (`R`: one number, or
/// the lane engine's lanes of them, [`Real`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body<R = f64> {
    /// M \[kg\].
    pub mass_kg: R,
    /// L \[m\].
    pub com_height_m: R,
    /// I = M·L² + I_c \[kg·m²\], about the ankle.
    pub inertia_kgm2: R,
    /// M·g·L \[N·m\].
    pub mgl_nm: R,
    /// M·L \[kg·m\].
    pub ml_kgm: R,
    /// 1/ω₀ = √(L/g) \[s\], for the extrapolated CoM.
    pub inv_w0_s: R,
}

impl Body {
    /// The pendulum constants of a passenger.
    pub fn of(passenger: &Passenger) -> Body {
        Body {
            mass_kg: passenger.mass_kg,
            com_height_m: passenger.com_height_m,
            inertia_kgm2: passenger.inertia_ankle_kgm2(),
            mgl_nm: passenger.gravity_stiffness_nm_per_rad(),
            ml_kgm: passenger.mass_kg * passenger.com_height_m,
            inv_w0_s: (passenger.com_height_m / GRAVITY_MPS2).sqrt(),
        }
    }
}

/// Below this |θ| \[rad\] [`sin_cos`] uses its polynomial; above, the C library.
pub const POLY_SIN_COS_MAX_RAD: f64 = 0.8;
/// Below this |θ| \[rad\] [`sin_cos`] uses shorter polynomials (to x¹¹ and x¹²).
pub const POLY_SHORT_MAX_RAD: f64 = 0.25;

/// (sin θ, cos θ), fast where passengers are: for |θ| < 0.8 rad (46°) by their Taylor
/// series to the x¹⁷ and x¹⁸ terms in Horner form (truncation below 1e-16 relative,
/// within a few ulp of the C library, tested), otherwise by `f64::sin_cos`. The
/// polynomial is exactly odd / even, so mirrored runs stay bit-identical mirrors;
/// the same input always takes the same branch, so runs stay deterministic.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() >= POLY_SIN_COS_MAX_RAD {
        return x.sin_cos();
    }
    if x.abs() < POLY_SHORT_MAX_RAD {
        return sin_cos_short(x);
    }
    sin_cos_long(x)
}

/// [`sin_cos`]'s polynomials for |x| < [`POLY_SHORT_MAX_RAD`]: to x¹¹ and x¹² the next
/// terms are below 1e-17 relative, and fewer Horner steps shorten the integrator's
/// dependency chain. Shared with the lane engine, which evaluates it lane-wise.
#[inline(always)]
pub(crate) fn sin_cos_short<R: Real>(x: R) -> (R, R) {
    let one = R::splat(1.0);
    let z = x * x;
    let mut s = one - z * R::splat(1.0 / (10.0 * 11.0));
    s = one - z * R::splat(1.0 / (8.0 * 9.0)) * s;
    s = one - z * R::splat(1.0 / (6.0 * 7.0)) * s;
    s = one - z * R::splat(1.0 / (4.0 * 5.0)) * s;
    s = one - z * R::splat(1.0 / (2.0 * 3.0)) * s;
    let mut c = one - z * R::splat(1.0 / (11.0 * 12.0));
    c = one - z * R::splat(1.0 / (9.0 * 10.0)) * c;
    c = one - z * R::splat(1.0 / (7.0 * 8.0)) * c;
    c = one - z * R::splat(1.0 / (5.0 * 6.0)) * c;
    c = one - z * R::splat(1.0 / (3.0 * 4.0)) * c;
    c = one - z * R::splat(1.0 / (1.0 * 2.0)) * c;
    (x * s, c)
}

/// [`sin_cos`]'s polynomials for |x| < [`POLY_SIN_COS_MAX_RAD`], to x¹⁷ and x¹⁸.
/// Shared with the lane engine.
#[inline(always)]
pub(crate) fn sin_cos_long<R: Real>(x: R) -> (R, R) {
    let one = R::splat(1.0);
    let z = x * x;
    // sin x = x·(1 − z/(2·3)·(1 − z/(4·5)·(1 − …)))
    let mut s = one - z * R::splat(1.0 / (16.0 * 17.0));
    s = one - z * R::splat(1.0 / (14.0 * 15.0)) * s;
    s = one - z * R::splat(1.0 / (12.0 * 13.0)) * s;
    s = one - z * R::splat(1.0 / (10.0 * 11.0)) * s;
    s = one - z * R::splat(1.0 / (8.0 * 9.0)) * s;
    s = one - z * R::splat(1.0 / (6.0 * 7.0)) * s;
    s = one - z * R::splat(1.0 / (4.0 * 5.0)) * s;
    s = one - z * R::splat(1.0 / (2.0 * 3.0)) * s;
    // cos x = 1 − z/(1·2)·(1 − z/(3·4)·(1 − …))
    let mut c = one - z * R::splat(1.0 / (17.0 * 18.0));
    c = one - z * R::splat(1.0 / (15.0 * 16.0)) * c;
    c = one - z * R::splat(1.0 / (13.0 * 14.0)) * c;
    c = one - z * R::splat(1.0 / (11.0 * 12.0)) * c;
    c = one - z * R::splat(1.0 / (9.0 * 10.0)) * c;
    c = one - z * R::splat(1.0 / (7.0 * 8.0)) * c;
    c = one - z * R::splat(1.0 / (5.0 * 6.0)) * c;
    c = one - z * R::splat(1.0 / (3.0 * 4.0)) * c;
    c = one - z * R::splat(1.0 / (1.0 * 2.0)) * c;
    (x * s, c)
}

/// Angular acceleration θ̈ \[rad/s²\] of the body about the ankle, floor motion
/// prescribed, in the vehicle frame (docs/model.md, eq. M1):
///
/// ```text
/// I·θ̈ = M·g·L·sin θ − M·L·a_b·cos θ − τ_ankle
/// ```
///
/// with θ the forward tilt, `a_b` the floor acceleration along the passenger's
/// facing direction and `τ_ankle` the total ankle torque on the body (positive
/// resists forward tilt). `(sin θ, cos θ)` are passed in because callers need them
/// for the ground reaction too. This corrects the report's eq. 4.8, whose inertia is
/// 13·M·L² instead of (13/12)·M·L².
#[inline(always)]
pub fn angular_acceleration_radps2<R: Real>(
    body: &Body<R>,
    sin_cos: (R, R),
    accel_body_mps2: R,
    ankle_torque_nm: R,
) -> R {
    let (s, c) = sin_cos;
    (body.mgl_nm * s - body.ml_kgm * accel_body_mps2 * c - ankle_torque_nm) / body.inertia_kgm2
}

/// The ankle torques \[N·m\] that put the centre of pressure exactly on the toe and
/// on the heel (docs/model.md, eq. M12): the most the flat foot can transmit. From
/// `τ = p·F_z` with F_z from eq. M6 and θ̈ from eq. M1, which is linear in τ:
/// `τ = p·(M·g − M·L·ω²·cos θ − M·L·sin θ·(M·g·L·sin θ − M·L·a_b·cos θ)/I) /
/// (1 − p·M·L·sin θ/I)`, with p = toe (returned first) and p = −heel.
#[inline]
pub fn foot_torque_limits_nm(
    body: &Body,
    sin_cos: (f64, f64),
    omega_radps: f64,
    accel_body_mps2: f64,
    toe_m: f64,
    heel_m: f64,
) -> (f64, f64) {
    let (s, c) = sin_cos;
    let ml = body.ml_kgm;
    let free = body.mgl_nm * s - ml * accel_body_mps2 * c;
    let fz0 = body.mass_kg * GRAVITY_MPS2
        - ml * omega_radps * omega_radps * c
        - ml * s * free / body.inertia_kgm2;
    let k = ml * s / body.inertia_kgm2;
    (
        toe_m * fz0 / (1.0 - toe_m * k),
        -heel_m * fz0 / (1.0 + heel_m * k),
    )
}

/// Vertical ground reaction F_z \[N\] (docs/model.md, eq. M6): the CoM is at height
/// L·cos θ, so `F_z = M·(g − L·(θ̈·sin θ + ω²·cos θ))`.
#[inline(always)]
pub fn vertical_force_n<R: Real>(
    body: &Body<R>,
    sin_cos: (R, R),
    omega_radps: R,
    alpha_radps2: R,
) -> R {
    let (s, c) = sin_cos;
    body.mass_kg
        * (R::splat(GRAVITY_MPS2)
            - body.com_height_m * (alpha_radps2 * s + omega_radps * omega_radps * c))
}

/// Horizontal position of the extrapolated centre of mass relative to the ankle \[m\],
/// corrected for the floor acceleration (docs/criteria.md, eq. C3):
/// `x + v/ω₀ − a_b/ω₀²` with `x = L·sin θ`, `v = L·ω·cos θ`, `ω₀ = √(g/L)`.
/// With `a_b = 0` this is Hof's (2005) XCoM.
#[inline(always)]
pub fn xcom_m<R: Real>(body: &Body<R>, sin_cos: (R, R), omega_radps: R, accel_body_mps2: R) -> R {
    let (s, c) = sin_cos;
    let l = body.com_height_m;
    let inv_w0 = body.inv_w0_s;
    l * s + l * omega_radps * c * inv_w0 - accel_body_mps2 * inv_w0 * inv_w0
}

/// Mechanical energy \[J\] of the free pendulum with an ankle spring of stiffness
/// `k_nm_per_rad` (docs/model.md, eq. M7), conserved when there is no damping, no
/// muscle torque and no floor acceleration:
/// `E = ½·I·ω² + ½·K·θ² + M·g·L·cos θ`.
pub fn energy_j(body: &Body, k_nm_per_rad: f64, theta_rad: f64, omega_radps: f64) -> f64 {
    0.5 * body.inertia_kgm2 * omega_radps * omega_radps
        + 0.5 * k_nm_per_rad * theta_rad * theta_rad
        + body.mgl_nm * theta_rad.cos()
}

/// Radius of gyration of the body about its long axis \[m\], 0.12 m: our choice. It
/// gives I_z = M·(0.12 m)² ≈ 1.1 kg·m² for the 50th-percentile man, the order of the
/// whole body's moment of inertia about its long axis with the arms at the sides.
/// I_z enters the planar equations only through terms in θ̇·φ̇ and θ̇² that are
/// products of two tilt rates (eqs. P2, P3), so its value hardly matters.
pub const AXIAL_RADIUS_OF_GYRATION_M: f64 = 0.12;

/// The two-angle pendulum's constants: the sagittal [`Body`] (whose inertia about
/// the ankle I = M·L² + I_c is also the frontal one: the body's inertia about its
/// centre of mass is taken the same about both horizontal axes) and the inertia
/// about the long axis I_z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarBody {
    /// The sagittal constants.
    pub body: Body,
    /// I_z \[kg·m²\].
    pub axial_kgm2: f64,
}

impl PlanarBody {
    /// The constants of a passenger.
    pub fn of(passenger: &Passenger) -> PlanarBody {
        PlanarBody {
            body: Body::of(passenger),
            axial_kgm2: passenger.mass_kg * AXIAL_RADIUS_OF_GYRATION_M * AXIAL_RADIUS_OF_GYRATION_M,
        }
    }
}

/// The two tilt angles' accelerations (θ̈, φ̈) \[rad/s²\] of the planar pendulum
/// (docs/model.md, eqs. P2 and P3, derived there by Lagrange's equations):
///
/// ```text
/// J(φ)·θ̈ = M·g·L·sin θ·cos φ − M·L·a_s·cos θ·cos φ − τ_s − 2(I_z − I)·sin φ·cos φ·φ̇·θ̇
/// I·φ̈    = M·g·L·cos θ·sin φ + M·L·a_s·sin θ·sin φ − M·L·a_l·cos φ − τ_f
///          + (I_z − I)·θ̇²·sin φ·cos φ
/// J(φ)   = I·cos²φ + I_z·sin²φ
/// ```
///
/// θ is the forward tilt (about the passenger's left axis, fixed to the floor), φ
/// the tilt to the passenger's left (about the forward axis carried by θ), so the
/// centre of mass sits at L·(sin θ·cos φ, sin φ, cos θ·cos φ). `a_s` and `a_l` are
/// the floor's acceleration along the passenger's forward and left axes (eq. P1),
/// τ_s and τ_f the ankle torques resisting a forward and a leftward tilt. With φ =
/// φ̇ = 0 this is eq. M1 term for term, to the bit. No term is dropped.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn planar_accelerations_radps2(
    p: &PlanarBody,
    (st, ct): (f64, f64),
    (sp, cp): (f64, f64),
    omega_radps: f64,
    phi_rate_radps: f64,
    (accel_forward_mps2, accel_left_mps2): (f64, f64),
    (torque_sagittal_nm, torque_frontal_nm): (f64, f64),
) -> (f64, f64) {
    let b = &p.body;
    let i = b.inertia_kgm2;
    let d = p.axial_kgm2 - i;
    let j = i * cp * cp + p.axial_kgm2 * sp * sp;
    let theta = (b.mgl_nm * st * cp
        - b.ml_kgm * accel_forward_mps2 * ct * cp
        - torque_sagittal_nm
        - 2.0 * d * sp * cp * phi_rate_radps * omega_radps)
        / j;
    let phi = (b.mgl_nm * ct * sp + b.ml_kgm * accel_forward_mps2 * st * sp
        - b.ml_kgm * accel_left_mps2 * cp
        - torque_frontal_nm
        + d * omega_radps * omega_radps * sp * cp)
        / i;
    (theta, phi)
}

/// Vertical ground reaction F_z \[N\] of the planar pendulum (docs/model.md, eq.
/// P4): the centre of mass is at height z = L·cos θ·cos φ, so `F_z = M·(g + z̈)`
/// with `z̈ = −L·(θ̈·sin θ·cos φ + φ̈·cos θ·sin φ + (θ̇² + φ̇²)·cos θ·cos φ −
/// 2·θ̇·φ̇·sin θ·sin φ)`. With φ = φ̇ = 0 this is eq. M6.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn planar_vertical_force_n(
    b: &Body,
    (st, ct): (f64, f64),
    (sp, cp): (f64, f64),
    (omega_radps, phi_rate_radps): (f64, f64),
    (alpha_radps2, phi_accel_radps2): (f64, f64),
) -> f64 {
    let w2 = omega_radps * omega_radps + phi_rate_radps * phi_rate_radps;
    b.mass_kg
        * (GRAVITY_MPS2
            - b.com_height_m
                * (alpha_radps2 * st * cp + phi_accel_radps2 * ct * sp + w2 * ct * cp
                    - 2.0 * omega_radps * phi_rate_radps * st * sp))
}

/// The sagittal extrapolated centre of mass of the planar pendulum \[m\] (eq. C3
/// with the centre of mass at x = L·sin θ·cos φ): `x + ẋ/ω₀ − a_s/ω₀²`, with
/// `ẋ = L·(θ̇·cos θ·cos φ − φ̇·sin θ·sin φ)`.
#[inline]
pub fn planar_xcom_m(
    b: &Body,
    (st, ct): (f64, f64),
    (sp, cp): (f64, f64),
    (omega_radps, phi_rate_radps): (f64, f64),
    accel_forward_mps2: f64,
) -> f64 {
    let l = b.com_height_m;
    let inv_w0 = b.inv_w0_s;
    l * st * cp + (l * omega_radps * ct * cp - l * st * sp * phi_rate_radps) * inv_w0
        - accel_forward_mps2 * inv_w0 * inv_w0
}

/// The ground's moment about the forward axis through the pivot, M_x = F_z·p_y
/// \[N·m\], from the frontal torque τ_f (docs/model.md, eq. P6): the joint's two
/// torques act about the floor's left axis and the forward axis carried by θ, and
/// the moment about the third axis n (the body's long axis at φ = 0) is the
/// constraint's, `c = n·dH/dt − n·(r × F)`, so
///
/// ```text
/// M_x = τ_f·cos θ + c·sin θ
/// c   = (I_z − I)·θ̈·sin φ·cos φ + θ̇·φ̇·(2I·sin²φ + I_z·(cos²φ − sin²φ))
///       + M·L·sin φ·(g·sin θ − a_s·cos θ)
/// ```
///
/// Standing still and tilted (θ̈ = θ̇ = φ̇ = 0), p_y = L·sin φ: the CoP under the CoM.
#[inline]
pub fn planar_moment_x_nm(
    p: &PlanarBody,
    (st, ct): (f64, f64),
    (sp, cp): (f64, f64),
    (omega_radps, phi_rate_radps): (f64, f64),
    alpha_radps2: f64,
    accel_forward_mps2: f64,
    torque_frontal_nm: f64,
) -> f64 {
    let b = &p.body;
    let (i, iz) = (b.inertia_kgm2, p.axial_kgm2);
    let c = (iz - i) * alpha_radps2 * sp * cp
        + omega_radps * phi_rate_radps * (2.0 * i * sp * sp + iz * (cp * cp - sp * sp))
        + b.ml_kgm * sp * (GRAVITY_MPS2 * st - accel_forward_mps2 * ct);
    torque_frontal_nm * ct + c * st
}

/// Mechanical energy \[J\] of the free planar pendulum (no floor motion, no ankle
/// torque; eq. P5), conserved by eqs. P2–P3:
/// `E = ½·J(φ)·θ̇² + ½·I·φ̇² + M·g·L·cos θ·cos φ`.
pub fn planar_energy_j(p: &PlanarBody, theta: f64, phi: f64, omega: f64, phi_rate: f64) -> f64 {
    let i = p.body.inertia_kgm2;
    let j = i * phi.cos() * phi.cos() + p.axial_kgm2 * phi.sin() * phi.sin();
    0.5 * j * omega * omega
        + 0.5 * i * phi_rate * phi_rate
        + p.body.mgl_nm * theta.cos() * phi.cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The polynomial agrees with the C library to a few ulp over its range, and
    /// switches to it beyond.
    #[test]
    fn polynomial_sin_cos_matches_libm() {
        let mut worst: f64 = 0.0;
        for i in -8000..=8000 {
            let x = i as f64 * 1e-4 + 1.234_567e-6;
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 4.0 * f64::EPSILON, "worst {worst:e}");
        assert_eq!(sin_cos(1.0), 1.0f64.sin_cos());
        assert_eq!(sin_cos(-0.3).0, -sin_cos(0.3).0);
    }
}
