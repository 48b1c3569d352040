//! Equations of motion, paper Eqs. 1-2 and 9-11: buoyancy, gravity, drag on the relative
//! wind and virtual mass; horizontal drift integrated as latitude and longitude on the
//! planet's sphere.
//!
//! Vectors are `[east, north, up]` in the local horizontal frame. The paper's balloon frame
//! (z out of the top, x and y out of the sides) is taken aligned with it: the aerobot
//! hangs upright (the paper lumps all masses as points, no swinging).

/// Buoyancy [N], the first term of Eq. 1: `rho_atm V g`.
#[inline]
pub fn buoyancy(rho_atm: f64, v_total: f64, g: f64) -> f64 {
    rho_atm * v_total * g
}

/// Virtual (added) mass [kg], paper Eq. 11: `C_m rho_atm V`.
#[inline]
pub fn virtual_mass(cm: f64, rho_atm: f64, v_total: f64) -> f64 {
    cm * rho_atm * v_total
}

/// Drag [N], paper Eqs. 9-10 (docs/requirements.md section 3):
/// `F = 1/2 rho |v_rel| diag(Cd_side A_side, Cd_side A_side, Cd_top A_top) v_rel`
/// with `v_rel` the aerobot velocity minus the wind. This is the paper's `F_drag`: it is
/// *subtracted* in Eq. 1 (it points along `v_rel`, the force on the aerobot is `-F`).
pub fn drag(rho_atm: f64, v_rel: [f64; 3], cd_side: f64, a_side: f64, cd_top: f64, a_top: f64) -> [f64; 3] {
    let speed = (v_rel[0] * v_rel[0] + v_rel[1] * v_rel[1] + v_rel[2] * v_rel[2]).sqrt();
    let q = 0.5 * rho_atm * speed;
    [q * cd_side * a_side * v_rel[0], q * cd_side * a_side * v_rel[1], q * cd_top * a_top * v_rel[2]]
}

/// Accelerations `[east, north, up]` [m/s2], paper Eq. 1 and its horizontal counterpart
/// (no buoyancy or gravity): `(m + m_virtual) dv/dt = F_b e_up - m g e_up - F_drag`.
pub fn acceleration(m_total: f64, m_virtual: f64, f_buoyancy: f64, g: f64, f_drag: [f64; 3]) -> [f64; 3] {
    let inertia = m_total + m_virtual;
    [-f_drag[0] / inertia, -f_drag[1] / inertia, (f_buoyancy - m_total * g - f_drag[2]) / inertia]
}

/// Rates of latitude and longitude [rad/s] for the horizontal velocity `v_east`, `v_north`
/// [m/s] at altitude `z` over a sphere of radius `radius`, given `cos_lat`, the cosine of
/// the latitude: `dlat/dt = v_n/(R+z)`, `dlon/dt = v_e/((R+z) cos lat)`. The cosine is
/// floored at 1e-9 (the pole itself is a coordinate singularity; a balloon within 6 mm of a
/// pole is not a use case).
pub fn position_rates(v_east: f64, v_north: f64, cos_lat: f64, z: f64, radius: f64) -> (f64, f64) {
    let r = radius + z;
    let cos_lat = cos_lat.abs().max(1e-9);
    (v_north / r, v_east / (r * cos_lat))
}

/// Steady vertical speed [m/s] through still air where drag balances the net static force
/// `f_net = F_b - m g` (Eq. 1 with `dv/dt = 0`): `sign(f) sqrt(2 |f| / (rho Cd_top A_top))`.
pub fn terminal_velocity(f_net: f64, rho_atm: f64, cd_top: f64, a_top: f64) -> f64 {
    let k = 0.5 * rho_atm * cd_top * a_top;
    if k <= 0.0 {
        return 0.0;
    }
    f_net.signum() * (f_net.abs() / k).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drag_balance_gives_zero_acceleration_at_terminal_velocity() {
        let (rho, a_top, cd_top) = (1.0, 19.6, 0.8);
        let f_net = 4.0;
        let w = terminal_velocity(f_net, rho, cd_top, a_top);
        assert!((w - (2.0 * 4.0 / (rho * cd_top * a_top)).sqrt()).abs() < 1e-15);
        let fd = drag(rho, [0.0, 0.0, w], 1.0, 15.0, cd_top, a_top);
        assert!((fd[2] - f_net).abs() < 1e-12);
        let m = 50.0;
        let g = 9.8;
        let a = acceleration(m, 3.0, m * g + f_net, g, fd);
        assert!(a[2].abs() < 1e-12);
        assert_eq!(terminal_velocity(-f_net, rho, cd_top, a_top), -w);
    }

    #[test]
    fn drag_uses_the_relative_wind_and_the_right_areas() {
        // A balloon at rest in a 3 m/s east wind is pushed east.
        let fd = drag(1.2, [-3.0, 0.0, 0.0], 1.0, 15.0, 0.8, 19.6);
        assert!((fd[0] - (-0.5 * 1.2 * 9.0 * 15.0)).abs() < 1e-12);
        let a = acceleration(40.0, 4.0, 0.0, 0.0, fd);
        assert!(a[0] > 0.0 && a[1] == 0.0);
        // The magnitude is the 3D speed: quadratic drag is not separable per axis.
        let fd = drag(1.0, [3.0, 0.0, 4.0], 1.0, 2.0, 1.0, 2.0);
        assert!((fd[2] - 0.5 * 5.0 * 2.0 * 4.0).abs() < 1e-12);
    }

    #[test]
    fn first_instant_acceleration_is_net_force_over_total_plus_virtual_mass() {
        let (rho, v, g, cm) = (1.0, 40.0, 9.78, 0.2);
        let m = 39.58;
        let fb = buoyancy(rho, v, g);
        let mv = virtual_mass(cm, rho, v);
        let a = acceleration(m, mv, fb, g, [0.0; 3]);
        assert!((a[2] - (rho * v - m) * g / (m + cm * rho * v)).abs() < 1e-14);
    }

    #[test]
    fn one_circumnavigation_of_the_equator() {
        let radius = 6_051_800.0;
        let z = 55_000.0;
        let (dlat, dlon) = position_rates(60.0, 0.0, 0f64.cos(), z, radius);
        assert_eq!(dlat, 0.0);
        let period = 2.0 * std::f64::consts::PI / dlon;
        assert!((period - 2.0 * std::f64::consts::PI * (radius + z) / 60.0).abs() < 1e-6);
        // At 60 degrees latitude a parallel is half as long.
        let (_, dlon60) = position_rates(60.0, 0.0, 60f64.to_radians().cos(), z, radius);
        assert!((dlon60 / dlon - 2.0).abs() < 1e-12);
    }
}
