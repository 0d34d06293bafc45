//! A hydrostatic tank with ghost walls (SPEC §4 check of the sign; CASES.md `hydrostatic`,
//! coarse): the column stays at rest and the bottom pressure is ρ0 g H.

use marea_boundary::{Motion, SlipCondition, Solid, Walls};
use marea_fluid::{Fluid, FluidConfig, GhostBoundary, Particles};
use nalgebra::{Point2, Vector2};

/// A tank `width` wide with water depth 1 m at H/Δx = `n`, hydrostatic, and its ghost walls.
fn tank(n: usize, width: f64) -> (Fluid, Walls, f64) {
    let h_col = 1.0;
    let dx = h_col / n as f64;
    let (rho0, g) = (1000.0, 9.81);
    let c0 = 10.0 * (2.0 * g * h_col).sqrt();
    let mut cfg = FluidConfig::new(dx, rho0, c0);
    cfg.gravity = Vector2::new(0.0, -g);
    cfg.nu = 1e-6;
    let mut p = Particles::default();
    let nx = (width / dx).round() as usize;
    for i in 0..nx {
        for j in 0..n {
            let (x, y) = ((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
            let pr = rho0 * g * (h_col - y);
            p.push(x, y, 0.0, 0.0, rho0 + pr / (c0 * c0), dx * dx);
        }
    }
    let fluid = Fluid::new(cfg.clone(), p).unwrap();
    let mut walls = Walls::new(&cfg);
    let t = (cfg.support() / dx).ceil() * dx;
    let solid =
        Solid::open_top_tank(Point2::new(0.0, 0.0), Point2::new(width, 1.5 * h_col), t).unwrap();
    walls
        .add(
            "tank",
            solid,
            SlipCondition::NoSlip,
            Motion::Fixed,
            Point2::origin(),
            Point2::origin(),
        )
        .unwrap();
    (fluid, walls, dx)
}

#[test]
fn hydrostatic_tank_stays_at_rest() {
    let (mut f, mut w, _dx) = tank(20, 2.0);
    assert!(w.ghost_count() > 0);
    let t_end = 2.0 * (1.0f64 / 9.81).sqrt();
    while f.time() < t_end {
        f.step_with(f64::INFINITY, Some(&mut w)).unwrap();
    }
    let umax = f.max_speed();
    let load = f.solid_loads()[0];
    let weight = 1000.0 * 9.81 * 1.0 * 2.0;
    eprintln!(
        "t = {}, steps {}, u_max = {umax:e}, load = {load:?}, weight {weight}",
        f.time(),
        f.steps()
    );
    assert!(umax < 0.05 * (9.81f64).sqrt(), "u_max = {umax}");
    assert!((load.force()[1] + weight).abs() < 0.02 * weight, "{load:?}");
}

/// Wall contact (an option beyond the thesis): a particle found inside the floor is put back
/// just above it, its velocity into the floor removed and the momentum given to the solid;
/// a particle outside, or one moving away from the wall, keeps its velocity.
#[test]
fn wall_contact_moves_particles_out_and_conserves_momentum() {
    use marea_fluid::Contact;
    let (f, mut w, dx) = tank(10, 1.0);
    w.set_contact(true);
    let mut x = vec![0.5, 0.3, 0.7];
    let mut y = vec![-0.2 * dx, 0.5 * dx, -0.1 * dx];
    let mut u = vec![1.0, 0.0, 0.5];
    let mut v = vec![-2.0, -1.0, 0.3];
    let m = vec![2.0, 2.0, 2.0];
    let near = vec![true, true, true];
    let mut imp = vec![[0.0; 3]];
    let (u0, v0) = (u.clone(), v.clone());
    let mut c = Contact {
        x: &mut x,
        y: &mut y,
        u: &mut u,
        v: &mut v,
        m: &m,
        near: &near,
        impulse: &mut imp,
    };
    let moved = w.contact(0.0, &mut c);
    assert_eq!(moved, 2);
    let _ = f;
    // Particle 0: back on the floor, vertical velocity (into the floor) removed, the
    // tangential one kept.
    assert!(y[0] > 0.0 && y[0] < 0.01 * dx, "y = {}", y[0]);
    assert_eq!((u[0], v[0]), (1.0, 0.0));
    // Particle 1 (outside) untouched; particle 2 (inside, moving out) moved, velocity kept.
    assert_eq!((y[1], u[1], v[1]), (0.5 * dx, 0.0, -1.0));
    assert!(y[2] > 0.0);
    assert_eq!((u[2], v[2]), (0.5, 0.3));
    // Fluid + solid momentum: the solid got what the fluid lost.
    let dp: [f64; 2] = [
        (0..3).map(|i| m[i] * (u[i] - u0[i])).sum(),
        (0..3).map(|i| m[i] * (v[i] - v0[i])).sum(),
    ];
    assert!((imp[0][0] + dp[0]).abs() < 1e-12 && (imp[0][1] + dp[1]).abs() < 1e-12);
    assert!((imp[0][1] - (-4.0)).abs() < 1e-12, "impulse {:?}", imp[0]);
    // All outside now: nothing moves, no impulse.
    let before = (x.clone(), y.clone(), u.clone(), v.clone(), imp.clone());
    let mut c = Contact {
        x: &mut x,
        y: &mut y,
        u: &mut u,
        v: &mut v,
        m: &m,
        near: &near,
        impulse: &mut imp,
    };
    assert_eq!(w.contact(0.0, &mut c), 0);
    assert_eq!((x, y, u, v, imp), before);
}
