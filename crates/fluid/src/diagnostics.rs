//! Conserved quantities and energy components of a particle state.

use crate::config::FluidConfig;
use crate::state::Particles;

/// Global quantities of a particle state (per unit depth), summed sequentially so they do not
/// depend on the thread count.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Diagnostics {
    /// Number of particles.
    pub particles: usize,
    /// Total mass Σ m_i (kg/m).
    pub mass: f64,
    /// Linear momentum Σ m_i u_i (kg/s per m depth).
    pub momentum: [f64; 2],
    /// Angular momentum about the origin Σ m_i (x_i v_i − y_i u_i) (kg m/s per m depth).
    pub angular_momentum: f64,
    /// Kinetic energy E_K = Σ m_i |u_i|²/2 (J/m).
    pub kinetic: f64,
    /// Potential energy of the body force E_P = −Σ m_i g·r_i (J/m).
    pub potential: f64,
    /// Compressible (elastic) energy of the linear state equation,
    /// E_C = Σ m_i c0² (ln(ρ_i/ρ0) + ρ0/ρ_i − 1) (J/m) (SPEC §7; thesis eq. 3.20), plus
    /// p_b Σ m_i (1/ρ0 − 1/ρ_i) with a background pressure p_b, so that in every case
    /// dE_C/dt = Σ m_i (p_i/ρ_i²) Dρ_i/Dt.
    pub compressible: f64,
    /// Internal energy Σ m_i e_i (J/m) from the internal-energy equation (SPEC §3).
    pub internal: f64,
    /// Largest speed (m/s).
    pub max_speed: f64,
    /// Smallest and largest density (kg/m³).
    pub rho_range: [f64; 2],
}

impl Diagnostics {
    /// Diagnostics of `p` with the constants of `cfg`.
    pub fn of(p: &Particles, cfg: &FluidConfig) -> Self {
        let mut d = Diagnostics {
            particles: p.len(),
            rho_range: [f64::INFINITY, f64::NEG_INFINITY],
            ..Default::default()
        };
        let (g, rho0, c02) = (cfg.gravity, cfg.rho0, cfg.c0 * cfg.c0);
        let pb = cfg.background_pressure;
        for i in 0..p.len() {
            let (m, u, v, r) = (p.m[i], p.u[i], p.v[i], p.rho[i]);
            d.mass += m;
            d.momentum[0] += m * u;
            d.momentum[1] += m * v;
            d.angular_momentum += m * (p.x[i] * v - p.y[i] * u);
            let s2 = u * u + v * v;
            d.kinetic += 0.5 * m * s2;
            d.potential -= m * (g.x * p.x[i] + g.y * p.y[i]);
            d.compressible += m * c02 * ((r / rho0).ln() + rho0 / r - 1.0);
            if pb != 0.0 {
                d.compressible += pb * m * (1.0 / rho0 - 1.0 / r);
            }
            d.internal += m * p.e[i];
            d.max_speed = d.max_speed.max(s2);
            d.rho_range[0] = d.rho_range[0].min(r);
            d.rho_range[1] = d.rho_range[1].max(r);
        }
        d.max_speed = d.max_speed.sqrt();
        d
    }

    /// E_K + E_P + Σ m e: conserved to time-integration error without δ, walls and external
    /// work (Benz 1989; SPEC §3).
    pub fn total_with_internal(&self) -> f64 {
        self.kinetic + self.potential + self.internal
    }
}
