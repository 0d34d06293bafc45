//! Conservation properties of the δ-SPH particle system (CASES.md §A `conservation`):
//! mass exact; linear and angular momentum to round-off; E_K + E_P + Σ m e conserved to
//! time-integration error without δ and walls; identical results with 1 and 2 threads.

use marea_fluid::{Diagnostics, Fluid, KernelKind, ViscousTerm};
use marea_tests::{RandomScene, by_id, random_fluid};
use proptest::prelude::*;

fn kernel() -> impl Strategy<Value = KernelKind> {
    prop_oneof![Just(KernelKind::Gaussian), Just(KernelKind::WendlandC2)]
}

fn scene() -> impl Strategy<Value = RandomScene> {
    (
        15usize..20,
        0.0f64..0.4,
        prop_oneof![Just(0.0), 0.0f64..0.2],
        prop_oneof![Just(0.0), 1e-4f64..1e-2],
        any::<bool>(),
        kernel(),
        any::<u64>(),
    )
        .prop_map(
            |(n, disorder, delta, nu, periodic, kernel, seed)| RandomScene {
                n,
                disorder,
                delta,
                nu,
                periodic,
                gravity: [0.0, 0.0],
                kernel,
                seed,
            },
        )
}

fn viscous_term() -> impl Strategy<Value = ViscousTerm> {
    prop_oneof![
        Just(ViscousTerm::MonaghanGingold),
        Just(ViscousTerm::CentralSmooth)
    ]
}

/// The random scene with the given form of the viscous term.
fn random_fluid_with(s: &RandomScene, term: ViscousTerm) -> Fluid {
    let f = random_fluid(s);
    let mut cfg = f.config().clone();
    cfg.viscous_term = term;
    Fluid::new(cfg, f.particles().clone()).expect("valid random scene")
}

fn masses_by_id(f: &Fluid) -> Vec<f64> {
    let p = f.particles();
    let mut m = vec![0.0; p.len()];
    for i in 0..p.len() {
        m[p.id[i] as usize] = p.m[i];
    }
    m
}

/// Largest |q(t) − q(0)| over `steps` steps of length `dt`.
fn max_drift(s: &RandomScene, dt: f64, steps: usize, q: impl Fn(&Diagnostics) -> f64) -> f64 {
    let mut f = random_fluid(s);
    let q0 = q(&f.diagnostics());
    let mut m: f64 = 0.0;
    for _ in 0..steps {
        f.step(dt).expect("stable step");
        m = m.max((q(&f.diagnostics()) - q0).abs());
    }
    m
}

fn run(f: &mut Fluid, steps: usize, dt_cap: f64) {
    for _ in 0..steps {
        f.step(dt_cap).expect("stable step");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Mass is exact (constant particle masses, no particle lost); linear momentum is conserved
    /// to round-off in periodic boxes and free patches (antisymmetric pair forces), angular
    /// momentum in free patches (central pair forces); with either form of the viscous term.
    #[test]
    fn mass_and_momenta(s in scene(), term in viscous_term()) {
        let mut f = random_fluid_with(&s, term);
        let m0 = masses_by_id(&f);
        let d0 = f.diagnostics();
        let p = f.particles();
        // Scale of momentum: Σ m |u| and of the impulses exchanged in the run.
        let scale: f64 = (0..p.len()).map(|i| p.m[i] * (p.u[i].hypot(p.v[i]))).sum();
        run(&mut f, 10, f64::INFINITY);
        let d1 = f.diagnostics();
        prop_assert_eq!(d0.particles, d1.particles);
        // Every particle keeps its mass to the last bit; the total differs only by the order
        // of summation (particles are re-sorted by cell every step).
        prop_assert_eq!(masses_by_id(&f), m0);
        prop_assert!((d1.mass - d0.mass).abs() <= 1e-14 * d0.mass);
        for k in 0..2 {
            let err = (d1.momentum[k] - d0.momentum[k]).abs() / scale;
            prop_assert!(err < 1e-13, "momentum[{}] relative change {:e}", k, err);
        }
    }

    /// The spatial discretisation conserves angular momentum exactly (central pair forces):
    /// the total torque of the right-hand side, Σ m_i r_i × Du_i/Dt, vanishes to round-off in a
    /// free patch, and so does the total force Σ m_i Du_i/Dt in any scene without body force;
    /// with either form of the viscous term (both central).
    #[test]
    fn zero_total_force_and_torque(s in scene(), term in viscous_term()) {
        let mut f = random_fluid_with(&s, term);
        let rates = f.evaluate_rates().expect("rates");
        let (du, dv) = (rates[1].to_vec(), rates[2].to_vec());
        let p = f.particles();
        let (mut fx, mut fy, mut tz, mut fscale, mut tscale) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..p.len() {
            let (ax, ay) = (p.m[i] * du[i], p.m[i] * dv[i]);
            fx += ax;
            fy += ay;
            tz += p.x[i] * ay - p.y[i] * ax;
            fscale += ax.hypot(ay);
            tscale += p.x[i].hypot(p.y[i]) * ax.hypot(ay);
        }
        prop_assert!(fx.abs() < 1e-13 * fscale && fy.abs() < 1e-13 * fscale,
            "total force ({:e}, {:e}) against Σ|m a| = {:e}", fx, fy, fscale);
        if !s.periodic {
            prop_assert!(tz.abs() < 1e-13 * tscale, "total torque {:e} against {:e}", tz, tscale);
        }
    }

    /// RK4 preserves linear invariants exactly but angular momentum (a quadratic invariant)
    /// only to its truncation error: in free patches the largest drift over the run is below
    /// 1e-9 of Σ m |r| |u| at CFL 0.125, and shrinks by ≥ 16 when that time step is divided by
    /// 4 (fourth order gives 256). The order is measured from CFL 0.125 down, not from CFL
    /// 0.5: with the δ-term a step of half the CFL limit can still be outside the asymptotic
    /// range (the scene saved in `proptest-regressions/conservation.txt`, δ = 0.19: drifts
    /// 5.6e-8, 6.2e-8, 6.0e-9, 4.3e-10, 2.9e-11 at CFL 0.5, 0.25, 0.125, 0.0625, 0.03125 — a
    /// ratio of 9.3 from 0.5 to 0.125, then 13.8 and 15.0 per halving; with δ = 0, 543 from 0.5
    /// to 0.125).
    #[test]
    fn angular_momentum_to_time_integration_error(mut s in scene()) {
        s.periodic = false;
        let a = random_fluid(&s);
        let (dt, _) = a.time_step();
        let lscale: f64 = {
            let p = a.particles();
            (0..p.len()).map(|i| p.m[i] * p.x[i].hypot(p.y[i]) * p.u[i].hypot(p.v[i])).sum()
        };
        let coarse = max_drift(&s, 0.125 * dt, 32, |d| d.angular_momentum);
        let fine = max_drift(&s, 0.03125 * dt, 128, |d| d.angular_momentum);
        prop_assert!(coarse < 1e-9 * lscale, "drift {:e} of {:e}", coarse, lscale);
        // The order test only bites when the coarse drift is well above round-off.
        prop_assume!(coarse > 1e3 * 1e-14 * lscale);
        prop_assert!(fine < coarse / 16.0 + 1e-14 * lscale, "drift {:e} -> {:e}", coarse, fine);
    }

    /// Without δ (and walls), E_K + E_P + Σ m e is conserved up to the RK4 error (the
    /// semi-discrete system conserves it exactly, SPEC §3): at CFL 0.5 the largest drift over
    /// the run is below 1e-3 of the energy exchanged between kinetic and internal energy, and
    /// dividing the time step by 4 shrinks it by ≥ 16 (fourth order: 256; the largest drift
    /// over the run is used because the end value can cross zero).
    #[test]
    fn energy_to_time_integration_error(mut s in scene(), g in -9.81f64..0.0) {
        s.delta = 0.0;
        if !s.periodic { s.gravity = [0.0, g]; }
        let a = random_fluid(&s);
        let (dt, _) = a.time_step();
        let e0 = a.diagnostics();
        let coarse = max_drift(&s, 0.5 * dt, 8, |d| d.total_with_internal());
        let fine = max_drift(&s, 0.125 * dt, 32, |d| d.total_with_internal());
        // Energy exchanged between kinetic and internal energy over the run.
        let mut b = random_fluid(&s);
        run(&mut b, 8, 0.5 * dt);
        let e1 = b.diagnostics();
        let exchanged = (e1.internal - e0.internal).abs() + (e1.kinetic - e0.kinetic).abs();
        prop_assert!(coarse < 1e-3 * exchanged, "drift {:e} vs exchanged {:e}", coarse, exchanged);
        let floor = 1e-13 * e0.kinetic.max(exchanged); // round-off
        prop_assume!(coarse > 1e3 * floor);
        prop_assert!(fine < coarse / 16.0 + floor, "drift {:e} -> {:e}", coarse, fine);
    }
}

/// The gather loops make the result independent of the thread count, to the last bit.
#[test]
fn identical_with_one_and_two_threads() {
    for (periodic, delta, nu) in [(true, 0.1, 1e-3), (false, 0.1, 0.0), (false, 0.0, 1e-2)] {
        let s = RandomScene {
            n: 20,
            disorder: 0.3,
            delta,
            nu,
            periodic,
            gravity: [0.0, -9.81],
            kernel: KernelKind::Gaussian,
            seed: 7,
        };
        let go = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    let mut f = random_fluid(&s);
                    run(&mut f, 15, f64::INFINITY);
                    (by_id(&f), f.diagnostics())
                })
        };
        let (a, da) = go(1);
        let (b, db) = go(2);
        assert_eq!(a, b, "particle fields differ between 1 and 2 threads");
        assert_eq!(da, db);
    }
}

/// Fluid–solid momentum exchange (SPEC §5): the fluid–fluid pairs cancel, so the fluid's
/// momentum rate net of gravity is exactly minus the load on the solid, Σ m_i (a_i − g) =
/// −F, and, the pair forces being central, Σ m_i r_i × (a_i − g) = −T about the origin (the
/// load's torque is taken at the ghosts, r_s × f_is = r_i × f_is). To round-off, for random
/// particles over a wall, a ball and a tank corner, random δ and ν, either wall condition.
mod walls {
    use super::*;
    use marea_boundary::{Motion, SlipCondition, Solid, Walls};
    use marea_fluid::GhostBoundary;
    use nalgebra::Point2;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn fluid_and_solid_momentum_balance(
            s in scene(), free_slip in any::<bool>(), gy in -10.0f64..0.0,
        ) {
            let s = RandomScene { periodic: false, gravity: [0.0, gy], ..s };
            let mut f = random_fluid(&s);
            let cfg = f.config().clone();
            let l = s.n as f64 * cfg.dx;
            let slip = if free_slip { SlipCondition::FreeSlip } else { SlipCondition::NoSlip };
            let mut w = Walls::new(&cfg);
            let o = Point2::origin();
            w.add("tank", Solid::open_top_tank(o, Point2::new(l, 2.0 * l), 0.4).unwrap(), slip, Motion::Fixed, o, o).unwrap();
            w.add("ball", Solid::ball(Point2::new(0.5 * l, 0.6 * l), 0.15 * l).unwrap(), slip, Motion::Fixed, o, o).unwrap();
            prop_assert!(w.ghost_count() > 0);
            let r = f.evaluate_rates_with(Some(&mut w)).unwrap();
            let (du, dv) = (r[1].to_vec(), r[2].to_vec());
            let p = f.particles();
            let (mut px, mut py, mut lz, mut scale) = (0.0, 0.0, 0.0, 0.0);
            for i in 0..p.len() {
                let (ax, ay) = (du[i] - cfg.gravity.x, dv[i] - cfg.gravity.y);
                px += p.m[i] * ax;
                py += p.m[i] * ay;
                lz += p.m[i] * (p.x[i] * ay - p.y[i] * ax);
                scale += p.m[i] * ax.hypot(ay) * (1.0 + p.x[i].hypot(p.y[i]));
            }
            let loads = f.solid_loads();
            prop_assert_eq!(loads.len(), 2);
            let fx: f64 = loads.iter().map(|l| l.force()[0]).sum();
            let fy: f64 = loads.iter().map(|l| l.force()[1]).sum();
            let t: f64 = loads.iter().map(|l| l.torque()).sum();
            let tol = 1e-11 * scale;
            prop_assert!((px + fx).abs() < tol, "x: fluid {} load {} (scale {})", px, fx, scale);
            prop_assert!((py + fy).abs() < tol, "y: fluid {} load {} (scale {})", py, fy, scale);
            prop_assert!((lz + t).abs() < tol, "torque: fluid {} load {} (scale {})", lz, t, scale);
        }
    }
}
