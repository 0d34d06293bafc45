//! Solid boundaries through the whole chain (case file → scene → runner), SPEC §4–5:
//! a fixed body piercing the free surface of a tank at rest (thesis §4.3.1), and prescribed
//! motions given as formulas against the named kinds.

use marea::Simulation;
use marea_case::Case;
use std::path::{Path, PathBuf};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The hydrostatic tank of `cases/hydrostatic.ron` at H/Δx = 20 with `extra` solids.
fn tank_with(extra: &str) -> Case {
    let text = std::fs::read_to_string(workspace().join("cases/hydrostatic.ron")).unwrap();
    let text = text.replace(
        "(name: \"tank\", shape: Tank(inner_min: (0.0, 0.0), inner_max: (2.0, 1.5))),",
        &format!(
            "(name: \"tank\", shape: Tank(inner_min: (0.0, 0.0), inner_max: (2.0, 1.5))),\n{extra}"
        ),
    );
    let mut case = Case::from_ron_str(&text, "walls-test").unwrap();
    case.set("resolution", "20").unwrap();
    case
}

/// A fixed rectangle 0.4 m wide piercing the surface of a tank at rest (H = 1 m, half of it
/// submerged down to y = 0.6 m): the ghosts above the free surface carry no pressure, the
/// body feels the hydrostatic load (buoyancy ρ0 g × 0.4 m × 0.4 m upwards, no net horizontal
/// force) and no spurious flow develops around it (no suction jet along the body).
#[test]
fn body_piercing_the_surface_feels_hydrostatic_load() {
    let case =
        tank_with("        (name: \"body\", shape: Rectangle(min: (0.8, 0.6), max: (1.2, 1.4))),");
    let scene = case.build().unwrap();
    let (rho0, g) = (1000.0, 9.81);
    let mut sim = Simulation::new(scene, false).unwrap();
    let t_end = 1.0; // ≈ 3 √(H/g)
    let mut worst_speed: f64 = 0.0;
    let mut fy = vec![];
    while sim.time() < t_end - 1e-12 {
        let t = (sim.time() + 0.05).min(t_end);
        sim.advance_to(t).unwrap();
        worst_speed = worst_speed.max(sim.fluid().max_speed());
        if sim.time() > 0.5 {
            fy.push(sim.solid_loads()[1].force()[1]);
        }
        assert_eq!(sim.particles_inside_walls(), 0, "t = {}", sim.time());
    }
    let buoyancy = rho0 * g * 0.4 * 0.4;
    let mean_fy = fy.iter().sum::<f64>() / fy.len() as f64;
    let fx = sim.solid_loads()[1].force()[0];
    eprintln!(
        "body load: mean Fy over t ∈ [0.5, 1] = {mean_fy:.2} N/m (buoyancy {buoyancy:.2}), Fx = {fx:.3e}, max speed {worst_speed:.3e} m/s"
    );
    assert!(
        (mean_fy - buoyancy).abs() < 0.03 * buoyancy,
        "Fy = {mean_fy} N/m against ρ0 g A = {buoyancy} N/m"
    );
    // Symmetric scene: no net horizontal load (the particle rearrangement breaks the symmetry
    // at round-off and grows: measured ≈ 1e-5 of the buoyancy).
    assert!(fx.abs() < 1e-3 * buoyancy, "Fx = {fx}");
    // The plain tank shows particle-rearrangement speeds ≈ 1e-2 √(gH) at this resolution; a
    // suction or adhesion jet at the piercing corners would be ≥ 0.1 √(gH).
    assert!(
        worst_speed < 0.05 * (g * 1.0f64).sqrt(),
        "max speed {worst_speed} m/s"
    );
    // Ghosts of the body whose node lies a support above the surface carry no pressure.
    let (ghosts, _, ny) = sim.fluid().ghosts();
    let support = sim.fluid().config().support();
    let c02 = sim.fluid().config().c0.powi(2);
    let mut dry = 0;
    for (g, &y_star) in ghosts.iter().zip(ny) {
        if g.solid == 1 && y_star > 1.0 + 1.5 * support {
            dry += 1;
            assert!(
                (c02 * (g.rho - rho0)).abs() < 1e-9 * rho0 * 9.81,
                "dry ghost at ({}, {}) has p = {}",
                g.x,
                g.y,
                c02 * (g.rho - rho0)
            );
        }
    }
    assert!(dry > 10, "{dry} dry ghosts");
}

/// A motion given as formulas equals the named kind with the same law, including its
/// velocity and acceleration (exmex symbolic derivatives).
#[test]
fn formula_motion_matches_the_named_sinusoid() {
    let named = tank_with("").solids[0].clone();
    let mut c1 = tank_with("");
    c1.solids[0] = marea_case::SolidSpec {
        motion: marea_case::MotionSpec::Sinusoidal {
            dof: marea_case::DofSpec::Roll,
            amplitude: 0.05,
            omega: 2.0,
            phase: 0.3,
            ramp: 0.0,
            centre: Some((1.0, 0.5)),
        },
        ..named.clone()
    };
    let mut c2 = tank_with("");
    c2.solids[0] = marea_case::SolidSpec {
        motion: marea_case::MotionSpec::Formula {
            x: "0".into(),
            y: "0".into(),
            theta: "0.05*sin(2*t+0.3)".into(),
            centre: Some((1.0, 0.5)),
        },
        ..named
    };
    let w1 = c1.build().unwrap().walls.unwrap();
    let w2 = c2.build().unwrap().walls.unwrap();
    for t in [0.0, 0.37, 1.2, 2.9] {
        let (f1, k1, _) = w1.solids()[0].motion.state(t);
        let (f2, k2, _) = w2.solids()[0].motion.state(t);
        assert!((f1.rotation.angle() - f2.rotation.angle()).abs() < 1e-14);
        assert!((f1.translation.vector - f2.translation.vector).norm() < 1e-14);
        assert!(
            (k1.omega - k2.omega).abs() < 1e-13,
            "{} vs {}",
            k1.omega,
            k2.omega
        );
        assert!(
            (k1.alpha - k2.alpha).abs() < 1e-12,
            "{} vs {}",
            k1.alpha,
            k2.alpha
        );
    }
}

/// Work done on the fluid by the pressure of the box's ghosts (J/m) and the largest kinetic
/// energy of the fluid (J/m) over `t_end` (s): the tank of `cases/floating_rest_fixed.ron`
/// deepened to 0.8 m of water at rest, with its fixed box 0.4 m × 0.2 m moved down to
/// y ∈ [0.3, 0.5] m (0.3 m under the surface, 0.3 m above the floor), at D/Δx = 10, under the
/// ghost divergence velocity `divergence` (`numerics.ghost_divergence`).
fn submerged_box_work(divergence: &str, t_end: f64) -> (f64, f64) {
    let text = std::fs::read_to_string(workspace().join("cases/floating_rest_fixed.ron")).unwrap();
    let mut text = text;
    for (from, to) in [
        ("\"depth\": 0.4", "\"depth\": 0.8"),
        ("max: (1.6, 0.4))]", "max: (1.6, 0.8))]"),
        ("inner_max: (1.6, 0.8)", "inner_max: (1.6, 1.2)"),
        ("(2.1, 1.2)", "(2.1, 1.6)"),
    ] {
        assert!(
            text.contains(from),
            "cases/floating_rest_fixed.ron changed: update this test"
        );
        text = text.replace(from, to);
    }
    let mut case = Case::from_ron_str(&text, "submerged-box-test").unwrap();
    case.set("resolution", "10").unwrap();
    case.set("numerics.ghost_divergence", divergence).unwrap();
    case.set("output.energy", "0.05").unwrap();
    let mut sim = Simulation::new(case.build().unwrap(), false).unwrap();
    let mut kinetic: f64 = 0.0;
    while sim.time() < t_end - 1e-12 {
        let t = (sim.time() + 0.05).min(t_end);
        sim.advance_to(t).unwrap();
        let row = sim.energy_row().unwrap().unwrap();
        kinetic = kinetic.max(row.kinetic);
        assert_eq!(sim.particles_inside_walls(), 0, "t = {}", sim.time());
    }
    let row = sim.energy_row().unwrap().unwrap();
    (row.ghost_integrals[1][0], kinetic)
}

/// A motionless solid does no work: a fixed box fully submerged in a tank at rest must not
/// feed the water. With SPEC §4's mirrored divergence velocity on the box (`Mirror`, what
/// `Auto` gives a fixed solid) its ghosts pump energy into the water (measured over 2.5 s:
/// +5.0 J/m of work, E_K up to 0.71 J/m, growing to +48 J/m by 7 s); with the wall velocity
/// (`Wall`, what `Auto` gives a rigid body) they do not (−0.05 J/m, E_K ≤ 0.07 J/m, the
/// tank's own lattice relaxation). The mirror's run is the check that the test can fail.
#[test]
fn fixed_submerged_box_does_no_work_on_still_water() {
    let (work, kinetic) = submerged_box_work("Wall", 2.5);
    // Scale: ρ0 g D³ with the box height D = 0.2 m (78.5 J/m).
    let scale = 1000.0 * 9.81 * 0.2f64.powi(3);
    eprintln!("submerged box, Wall: work of its ghosts {work:.3e} J/m, max E_K {kinetic:.3e} J/m");
    assert!(
        work < 5e-3 * scale,
        "the box's ghosts did {work} J/m of work"
    );
    assert!(kinetic < 2e-3 * scale, "max kinetic energy {kinetic} J/m");
}

/// `numerics.ghost_divergence: Auto` gives the wall velocity to a rigid body the liquid
/// surrounds and SPEC §4's mirror to every other solid and to a body that holds the liquid; a
/// solid's own `ghost_divergence` and the global `Mirror` / `Wall` override it.
#[test]
fn ghost_divergence_resolves_by_the_solids_role() {
    use marea_boundary::DivergenceMirror::{Mirror, Wall};
    let text = std::fs::read_to_string(workspace().join("cases/floating_rest.ron")).unwrap();
    let mut case = Case::from_ron_str(&text, "divergence-test").unwrap();
    case.set("resolution", "10").unwrap();
    assert!(case.solids[1].body.is_some());
    assert_eq!(
        (case.solid_divergence(0), case.solid_divergence(1)),
        (Mirror, Wall)
    );
    let sim = Simulation::new(case.clone().build().unwrap(), false).unwrap();
    let walls = sim.walls().unwrap();
    assert_eq!(walls.solids()[0].divergence, Mirror);
    assert_eq!(walls.solids()[1].divergence, Wall);
    case.set("numerics.ghost_divergence", "Mirror").unwrap();
    assert_eq!(
        (case.solid_divergence(0), case.solid_divergence(1)),
        (Mirror, Mirror)
    );
    case.solids[0].ghost_divergence = Some(marea_case::GhostDivergence::Wall);
    assert_eq!(
        (case.solid_divergence(0), case.solid_divergence(1)),
        (Wall, Mirror)
    );
    case.set("numerics.ghost_divergence", "Auto").unwrap();
    assert_eq!(
        (case.solid_divergence(0), case.solid_divergence(1)),
        (Wall, Wall)
    );
    // A body that holds the liquid (the pendulum's tank, a Union with a Tank) takes the mirror.
    let text = std::fs::read_to_string(workspace().join("cases/pendulum_tld.ron")).unwrap();
    let mut case = Case::from_ron_str(&text, "divergence-test").unwrap();
    assert!(case.solids[0].body.is_some() && case.solids[0].shape.holds_fluid());
    case.solids[0].ghost_divergence = None;
    assert_eq!(case.solid_divergence(0), Mirror);
    case.solids[0].ghost_divergence = Some(marea_case::GhostDivergence::Wall);
    assert_eq!(case.solid_divergence(0), Wall);
}

/// Fickian particle shifting with the ghosts as filled space (`marea_fluid::shifting`) leaves
/// a tank at rest at rest: the tank of `cases/hydrostatic.ron` at H/Δx = 20 over 1.6 s
/// (5 √(H/g)). The start-up of the weakly compressible state moves the particles at up to
/// 0.09 m/s near the top corners in the first 0.2 s, with or without shifting, and at
/// ≈ 0.025 m/s over the last 0.4 s without it. With Sun et al.'s anti-clustering term
/// (R = 0.2) and the ghosts in the sums the square lattice next to the walls turns into a
/// flow at the floor instead, 0.28 m/s at 1.6 s, which is why scenes with solids get R = 0.
#[test]
fn fickian_shifting_keeps_a_tank_at_rest() {
    let mut case = tank_with("");
    case.set("numerics.shifting", "Fickian").unwrap();
    let mut sim = Simulation::new(case.build().unwrap(), false).unwrap();
    let (mut late, mut inside): (f64, usize) = (0.0, 0);
    while sim.time() < 1.6 - 1e-12 {
        let t = (sim.time() + 0.05).min(1.6);
        sim.advance_to(t).unwrap();
        if sim.time() > 1.2 - 1e-12 {
            late = late.max(sim.fluid().max_speed());
        }
        inside = inside.max(sim.particles_inside_walls());
    }
    eprintln!("tank at rest with Fickian shifting: max speed over [1.2, 1.6] s {late:.4e} m/s");
    assert_eq!(inside, 0);
    assert!(
        late < 0.04,
        "max speed {late} m/s (≈ 0.025 m/s without shifting)"
    );
}

/// The void area (m²/m) in the band `y ∈ [y0, y1]`, `x ∈ [x0, x1]`: the band's area minus the
/// volumes m/ρ of the particles in it.
fn void_in(sim: &Simulation, [x0, x1, y0, y1]: [f64; 4]) -> f64 {
    let p = sim.fluid().particles();
    let filled: f64 = (0..p.len())
        .filter(|&i| p.x[i] > x0 && p.x[i] < x1 && p.y[i] >= y0 && p.y[i] < y1)
        .map(|i| p.m[i] / p.rho[i])
        .sum();
    (x1 - x0) * (y1 - y0) - filled
}

/// Mean void under the face (m²/m) over t ∈ [0.5, 1] s of a fixed box 0.2 m × 0.1 m held
/// 0.2 m above the floor of a tank 0.6 m × 0.4 m, with the fluid started a gap of 1 Δx
/// (Δx = 0.02 m) away from its bottom and top faces, under `shifting`; and the void at t = 0.
fn void_under_a_face(shifting: &str) -> (f64, f64) {
    let text = r#"Case(
        name: "gap", description: "fixed box, fluid started 1 dx away from its faces",
        constants: {"depth": 0.4},
        physics: (rho0: 1000.0, nu: 1.0e-6, gravity: (0.0, -9.81)),
        resolution: (length: 0.2, divisions: 10),
        numerics: (kernel: Gaussian, h_over_dx: 1.33, delta: 0.1, cfl: 1.0, integrator: Rk4,
            c0: None, u_max: None, wall_contact: true, shifting: SHIFTING),
        domain: (bounds: Some(((-0.5, -0.5), (1.1, 1.0)))),
        fluid: [Rectangle(min: (0.0, 0.0), max: (0.2, 0.4)), Rectangle(min: (0.4, 0.0), max: (0.6, 0.4)),
                Rectangle(min: (0.2, 0.0), max: (0.4, 0.18)), Rectangle(min: (0.2, 0.32), max: (0.4, 0.4))],
        solids: [
            (name: "tank", shape: Tank(inner_min: (0.0, 0.0), inner_max: (0.6, 0.6))),
            (name: "box", shape: Rectangle(min: (0.2, 0.2), max: (0.4, 0.3))),
        ],
        initial: (velocity: ("0", "0"), pressure: Formula("rho0*g*max(depth-y, 0)")),
        end_time: 1.0,
        output: (dir: "out/gap"),
    )"#
    .replace("SHIFTING", shifting);
    let case = Case::from_ron_str(&text, "gap-test").unwrap();
    let mut sim = Simulation::new(case.build().unwrap(), false).unwrap();
    let band = [0.2, 0.4, 0.14, 0.2];
    let start = void_in(&sim, band);
    let mut late = vec![];
    for k in 1..=10 {
        sim.advance_to(0.1 * k as f64).unwrap();
        if k >= 5 {
            late.push(void_in(&sim, band));
        }
        assert_eq!(sim.particles_inside_walls(), 0, "t = {}", sim.time());
    }
    (late.iter().sum::<f64>() / late.len() as f64, start)
}

/// A void under a face is filled by the Fickian shifting (the ghosts count as filled space)
/// and not by the continuity density alone, which keeps a sparse layer at its adjusted
/// density (see `marea_boundary::fields`, item 3). Measured: 37 % of the initial gap stays
/// without shifting, about 6 % with it.
#[test]
fn fickian_shifting_fills_a_void_under_a_face() {
    let (none, gap) = void_under_a_face("None");
    let (fickian, _) = void_under_a_face("Some(Fickian)");
    eprintln!(
        "void under the face: {gap:.3e} m²/m at t = 0; mean over [0.5, 1] s: {none:.3e} without \
         shifting, {fickian:.3e} with Fickian shifting"
    );
    assert!(fickian < 0.2 * gap, "{fickian} of {gap}");
    assert!(
        fickian < 0.5 * none,
        "{fickian} against {none} without shifting"
    );
}

/// The summary's momentum drift counts what the walls take (issue 16: for a tank at rest it
/// read M g t, the weight the floor carries): P(t) − P(0) − M g t + ∫ ΣF_b dt closes to
/// round-off, while M g t itself is large.
#[test]
fn a_tank_at_rest_has_no_momentum_drift() {
    let mut case = tank_with("");
    case.set("resolution", "10").unwrap();
    case.set("end_time", "0.3").unwrap();
    case.set("output.frames", "None").unwrap();
    case.set("output.series", "None").unwrap();
    let scene = case.build().unwrap();
    let mass: f64 = scene.fluid.particles().m.iter().sum();
    let mut sim = Simulation::new(scene, false).unwrap();
    let s = sim.run(false).unwrap();
    let weight_impulse = mass * 9.81 * 0.3;
    assert!(weight_impulse > 100.0, "{weight_impulse}");
    let [px, py] = s.momentum_drift;
    assert!(
        px.abs() < 1e-9 * weight_impulse && py.abs() < 1e-9 * weight_impulse,
        "drift ({px:e}, {py:e}) against M g t = {weight_impulse:e}"
    );
}

/// A gauge mounted on a swaying tank (`cases/sloshing_shallow.ron`, h/Δx = 4) reads the line
/// that moves with the tank: at t = 0.3 s it gives exactly what a fixed gauge placed where
/// the mounted line is then reads, and not what a fixed gauge at its t = 0 place reads (the
/// wave from the left wall is passing there).
#[test]
fn a_gauge_mounted_on_a_swaying_tank_follows_it() {
    let text = std::fs::read_to_string(workspace().join("cases/sloshing_shallow.ron")).unwrap();
    // The case's sway: A = 2.333 h, ω = 1.231 √(g k1 tanh k1 h), h = 0.03 m, k1 = π/L, L = 1 m.
    let k1 = std::f64::consts::PI;
    let (t_end, a) = (0.3f64, 2.333 * 0.03);
    let w = 1.231 * (9.81 * k1 * (k1 * 0.03f64).tanh()).sqrt();
    let moved = 0.05 + a * (w * t_end).sin();
    let from = "gauges: [(name: \"G005\", x: 0.05, y_range: (0.0, 0.3), solid: Some(\"tank\"))],";
    assert!(text.contains(from));
    let to = format!(
        "gauges: [(name: \"G005\", x: 0.05, y_range: (0.0, 0.3), solid: Some(\"tank\")), \
         (name: \"there\", x: {moved:.17}, y_range: (0.0, 0.3)), \
         (name: \"start\", x: 0.05, y_range: (0.0, 0.3))],"
    );
    let mut case = Case::from_ron_str(&text.replace(from, &to), "gauge-test").unwrap();
    case.set("resolution", "4").unwrap();
    let mut sim = Simulation::new(case.build().unwrap(), false).unwrap();
    sim.advance_to(t_end).unwrap();
    let e = sim.gauge_elevations();
    eprintln!(
        "mounted {:.6e}, fixed where it is {:.6e}, fixed where it was {:.6e}",
        e[0], e[1], e[2]
    );
    assert!((e[0] - e[1]).abs() < 1e-9, "{e:?}");
    assert!((e[0] - e[2]).abs() > 1e-4, "{e:?}");
}

/// `cases/hydrostatic.ron` at H/Δx = 10 with its tank replaced by `solids` (RON list items)
/// and the domain by `bounds`.
fn tank_of(solids: &str, bounds: &str) -> Case {
    let text = std::fs::read_to_string(workspace().join("cases/hydrostatic.ron")).unwrap();
    let text = text
        .replace(
            "(name: \"tank\", shape: Tank(inner_min: (0.0, 0.0), inner_max: (2.0, 1.5))),",
            solids,
        )
        .replace("bounds: Some(((-0.5, -0.5), (2.5, 2.0)))", bounds);
    let mut case = Case::from_ron_str(&text, "walls-test").unwrap();
    case.set("resolution", "10").unwrap();
    case
}

/// A tank built from three solids that meet at its bottom corners (a floor under two walls,
/// each two kernel supports thick) is the `Tank` shape to round-off: the floor's face under a
/// wall faces no reachable space, so no ghost is mirrored through it, and the corner's ghosts
/// are those of the tank's own corner. Without the reach rule the pieces' run stopped at
/// t = 0.27 s (a particle at ρ = 1.37 ρ0 inside the left wall, measured).
#[test]
fn a_floor_and_two_walls_hold_water_as_a_tank_does() {
    let run = |mut case: Case| {
        case.end_time = 0.5;
        let mut sim = Simulation::new(case.build().unwrap(), false).unwrap();
        sim.advance_to(0.5).unwrap();
        let p = sim.fluid().particles();
        let ek: f64 = (0..p.m.len())
            .map(|i| 0.5 * p.m[i] * (p.u[i] * p.u[i] + p.v[i] * p.v[i]))
            .sum();
        (ek, sim.fluid().max_speed(), sim.particles_inside_walls())
    };
    let bounds = "bounds: Some(((-1.0, -1.0), (3.0, 2.0)))";
    let tank = run(tank_of(
        "(name: \"tank\", shape: Tank(inner_min: (0.0, 0.0), inner_max: (2.0, 1.5), thickness: Some(0.8))),",
        bounds,
    ));
    let pieces = run(tank_of(
        "(name: \"floor\", shape: Rectangle(min: (-0.8, -0.8), max: (2.8, 0.0))),
        (name: \"left\", shape: Rectangle(min: (-0.8, 0.0), max: (0.0, 1.5))),
        (name: \"right\", shape: Rectangle(min: (2.0, 0.0), max: (2.8, 1.5))),",
        bounds,
    ));
    eprintln!(
        "tank: E_K {:.6e} J/m, max speed {:.6e} m/s; pieces: E_K {:.6e}, {:.6e}",
        tank.0, tank.1, pieces.0, pieces.1
    );
    assert_eq!(pieces.2, 0, "particles inside the walls");
    assert!(
        (pieces.0 - tank.0).abs() <= 1e-9 * tank.0 && (pieces.1 - tank.1).abs() <= 1e-9 * tank.1,
        "pieces {pieces:?} against the tank {tank:?}"
    );
}

/// A closed tank whose lid (one solid) overlaps its walls (another solid), both one kernel
/// support thick, stays at rest with WendlandC2 at h/Δx = 2 (the kernel whose lattice is
/// stable under pressure, tests/rest.rs): the ghosts of the nodes both solids cover are kept
/// once, Γ_s* counts both, and no ghost is mirrored through the lid's top or the walls'
/// outer faces. Without the rule the same scene reached 1.3 m/s (measured, t ≤ 12 s).
#[test]
fn a_lid_over_thin_walls_keeps_a_closed_tank_at_rest() {
    let mut case = Case::load(workspace().join("cases/closed_tank.ron")).unwrap();
    for (k, v) in [
        ("numerics.kernel", "WendlandC2"),
        ("numerics.h_over_dx", "2.0"),
        (
            "solids.tank.shape",
            "Union([Tank(inner_min: (0.0, 0.0), inner_max: (2.0, 1.5)), Rectangle(min: (-0.6, 1.0), max: (2.6, 1.6))])",
        ),
    ] {
        case.set(k, v).unwrap();
    }
    let one = case.clone();
    // The same as two solids.
    let text = std::fs::read_to_string(workspace().join("cases/closed_tank.ron")).unwrap();
    let start = text.find("solids: [").unwrap();
    let end = text.find("    initial:").unwrap();
    let two_text = format!(
        "{}solids: [
        (name: \"tank\", shape: Tank(inner_min: (0.0, 0.0), inner_max: (2.0, 1.5))),
        (name: \"lid\", shape: Rectangle(min: (-0.6, 1.0), max: (2.6, 1.6))),
    ],
{}",
        &text[..start],
        &text[end..]
    );
    let mut two = Case::from_ron_str(&two_text, "walls-test").unwrap();
    two.set("numerics.kernel", "WendlandC2").unwrap();
    two.set("numerics.h_over_dx", "2.0").unwrap();
    let sqrt_gh = 9.81f64.sqrt();
    for (name, case) in [("union", one), ("two solids", two)] {
        let mut sim = Simulation::new(case.build().unwrap(), false).unwrap();
        let mut worst: f64 = 0.0;
        while sim.time() < 6.0 - 1e-12 {
            let t = (sim.time() + 0.5).min(6.0);
            sim.advance_to(t).unwrap();
            if sim.time() > 1.6 {
                worst = worst.max(sim.fluid().max_speed());
            }
            assert_eq!(
                sim.particles_inside_walls(),
                0,
                "{name}, t = {}",
                sim.time()
            );
        }
        eprintln!("closed tank, thin walls ({name}): max speed after 1.6 s {worst:.3e} m/s");
        assert!(worst < 1e-3 * sqrt_gh, "{name}: max speed {worst} m/s");
    }
}

/// `cases/closed_tank.ron` (H = 1 m, H/Δx = 10) with WendlandC2 at h/Δx = 2, its fluid
/// `fluid` and its solid `shape` (RON), the domain widened to `x_max`.
fn closed_tank_of(fluid: &str, shape: &str, x_max: f64) -> Case {
    let text = std::fs::read_to_string(workspace().join("cases/closed_tank.ron")).unwrap();
    let text = text
        .replace(
            "fluid: [Rectangle(min: (0.0, 0.0), max: (2.0, 1.0))]",
            fluid,
        )
        .replace(
            "bounds: Some(((-1.2, -1.2), (3.2, 2.5)))",
            &format!("bounds: Some(((-1.2, -1.2), ({x_max}, 2.5)))"),
        );
    let mut case = Case::from_ron_str(&text, "walls-test").unwrap();
    case.set("solids.tank.shape", shape).unwrap();
    case.set("numerics.kernel", "WendlandC2").unwrap();
    case.set("numerics.h_over_dx", "2.0").unwrap();
    case
}

/// The largest speed (m/s) after 5 √(H/g) up to `t_end` (s), asserting that no particle
/// enters a wall.
fn worst_speed_at_rest(case: Case, t_end: f64, name: &str) -> f64 {
    let mut sim = Simulation::new(case.build().unwrap(), false).unwrap();
    let mut worst: f64 = 0.0;
    while sim.time() < t_end - 1e-12 {
        let t = (sim.time() + 0.5).min(t_end);
        sim.advance_to(t).unwrap();
        if sim.time() > 1.6 {
            worst = worst.max(sim.fluid().max_speed());
        }
        let inside = sim.particles_inside_walls();
        assert_eq!(inside, 0, "{name}, t = {}", sim.time());
    }
    worst
}

/// Walls at an angle to the particle lattice hold water at rest as the axis-aligned ones do
/// (issue 15). The closed tank of `cases/closed_tank.ron` with its right wall leaning out at
/// 60°, 45° and 30° from the floor, so that it meets the lid in an acute corner of that
/// angle, and with 45° chamfers in both bottom corners (a face through a row of lattice
/// nodes). WendlandC2 at h/Δx = 2, to 6 s. Measured (largest speed after 5 √(H/g), to 10 s):
/// axis-aligned 1.1e-4 m/s; leaning walls 1.7e-4 / 1.9e-4 / 2.3e-4 m/s, chamfers 9.9e-5 m/s.
/// Before the ghosts of an acute corner were mirrored by images (`marea_boundary::ghosts`)
/// the leaning walls reached 4.2 m/s, 10 m/s and a blow-up (particles through the lid), and
/// before the filler and the ghosts agreed on the nodes of a face (`Solid::holds_node`) the
/// chamfers reached 1.1 m/s with 15 particles in the walls.
#[test]
fn walls_at_an_angle_to_the_lattice_hold_water_at_rest() {
    let sqrt_gh = 9.81f64.sqrt();
    let mut cases = Vec::new();
    for deg in [60.0f64, 45.0, 30.0] {
        // The wall's face: x = 2 + y cot(angle), through (2, 0).
        let c = 1.0 / deg.to_radians().tan();
        let far = 2.0 + 2.0 * c + 1.5;
        let fluid = format!(
            "fluid: [Polygon(vertices: [(0.0, 0.0), (2.0, 0.0), ({}, 1.0), (0.0, 1.0)])]",
            2.0 + c
        );
        let shape = format!(
            "Union([Rectangle(min: (-1.0, -0.8), max: ({far}, 0.0)), \
             Rectangle(min: (-0.8, -0.8), max: (0.0, 2.0)), \
             Rectangle(min: (-1.0, 1.0), max: ({far}, 2.0)), \
             Polygon(vertices: [({}, -0.8), ({far}, -0.8), ({far}, 2.0), ({}, 2.0)])])",
            2.0 - 0.8 * c,
            2.0 + 2.0 * c
        );
        cases.push((
            format!("right wall at {deg}°"),
            closed_tank_of(&fluid, &shape, far + 0.5),
        ));
    }
    let fluid = "fluid: [Rectangle(min: (0.0, 0.0), max: (2.0, 1.0))]";
    let chamfered = "Union([Tank(inner_min: (0.0, 0.0), inner_max: (2.0, 1.5), thickness: Some(0.8)), \
         Rectangle(min: (-1.0, 1.0), max: (3.0, 2.0)), \
         Polygon(vertices: [(1.5, 0.0), (2.0, 0.0), (2.0, 0.5)]), \
         Polygon(vertices: [(0.0, 0.0), (0.5, 0.0), (0.0, 0.5)])])";
    cases.push((
        "45° chamfers".to_string(),
        closed_tank_of(fluid, chamfered, 3.2),
    ));
    for (name, case) in cases {
        let worst = worst_speed_at_rest(case, 6.0, &name);
        eprintln!("closed tank, {name}: max speed after 1.6 s {worst:.3e} m/s");
        assert!(worst < 1e-3 * sqrt_gh, "{name}: max speed {worst} m/s");
    }
}

/// `cases/wave_flap.ron` cut to a flume 1 m long (H/Δx = 20, no damping zone, no wall
/// contact) with the flap's motion `motion` (RON).
fn short_flume(motion: &str) -> Case {
    let text = std::fs::read_to_string(workspace().join("cases/wave_flap.ron")).unwrap();
    let mut text = text.replace(
        "motion: WaveMaker(kind: Flap(hinge: (0.0, 0.0)), height: 0.0496, period: 1.2, depth: 0.4, ramp: 2.4),",
        &format!("motion: {motion},"),
    );
    for (from, to) in [
        (
            "fluid: [Rectangle(min: (0.0, 0.0), max: (10.0, 0.4))]",
            "fluid: [Rectangle(min: (0.0, 0.0), max: (1.0, 0.4))]",
        ),
        (
            "Tank(inner_min: (-0.6, 0.0), inner_max: (10.0, 0.8))",
            "Tank(inner_min: (-0.6, 0.0), inner_max: (1.0, 0.8))",
        ),
        (
            "damping_zones: [(start: 8.0, end: 10.0, strength: 20.0)],",
            "",
        ),
        (
            "bounds: Some(((-1.0, -0.5), (10.6, 1.5)))",
            "bounds: Some(((-1.0, -0.5), (1.6, 1.5)))",
        ),
        ("wall_contact: true,", "wall_contact: false,"),
        (
            "(name: \"P_far\", at: (3.0, 0.0)),",
            "(name: \"P_far\", at: (0.6, 0.0)),",
        ),
        ("(name: \"G1\", x: 1.0, y_range: (0.0, 0.8)),", ""),
        ("(name: \"G2\", x: 2.0, y_range: (0.0, 0.8)),", ""),
        ("(name: \"G3\", x: 3.0, y_range: (0.0, 0.8)),", ""),
    ] {
        assert!(text.contains(from), "wave_flap.ron changed: {from}");
        text = text.replace(from, to);
    }
    Case::from_ron_str(&text, "walls-test").unwrap()
}

/// The probes' pressures (Pa) averaged over `[from, to]` (s), sampled every 0.01 s, and the
/// largest speed (m/s) over the run.
fn probe_means(case: Case, from: f64, to: f64) -> (Vec<f64>, f64) {
    let mut sim = Simulation::new(case.build().unwrap(), false).unwrap();
    let (mut sum, mut n, mut speed) = (Vec::new(), 0.0, 0.0f64);
    while sim.time() < to - 1e-12 {
        sim.advance_to((sim.time() + 0.01).min(to)).unwrap();
        speed = speed.max(sim.fluid().max_speed());
        assert_eq!(sim.particles_inside_walls(), 0, "t = {}", sim.time());
        if sim.time() >= from - 1e-12 {
            let p = sim.probe_pressures();
            sum.resize(p.len(), 0.0);
            for (s, v) in sum.iter_mut().zip(&p) {
                *s += v;
            }
            n += 1.0;
        }
    }
    (sum.iter().map(|s| s / n).collect(), speed)
}

/// A moving solid sees a still one where they meet (issue 15: "a paddle beside a floor").
/// The flap of `cases/wave_flap.ron`, hinged at the floor, held still by a motion law that
/// does not move it (`Formula` of zeros: a moving solid to the ghosts, which place it at
/// every stage) must leave the water as the same flap declared `Fixed` does. Probes beside
/// the hinge on the flap (0, 0.06) m and on the floor (0.06, 0) m and on the floor away from
/// it, averaged over t ∈ [1, 1.5] s. Measured (H/Δx = 20): identical to the printed digits;
/// before the ghosts of moving solids saw the other solids (`Walls::meet`), the floor probe
/// beside the hinge read 4.7 % low and the flap's 0.9 % (the floor's ghosts under the flap
/// and the flap's under the floor mirrored into each other and stayed inactive).
#[test]
fn a_moving_solid_beside_a_still_one_sees_it() {
    let (fixed, v_fixed) = probe_means(short_flume("Fixed"), 1.0, 1.5);
    let (held, v_held) = probe_means(
        short_flume("Formula(x: \"0\", y: \"0\", theta: \"0\", centre: Some((0.0, 0.0)))"),
        1.0,
        1.5,
    );
    eprintln!(
        "probes (flap, floor by the hinge, floor away), fixed {fixed:.1?} Pa, max speed \
         {v_fixed:.3e} m/s; held by a law {held:.1?} Pa, {v_held:.3e} m/s"
    );
    for (k, (a, b)) in fixed.iter().zip(&held).enumerate() {
        assert!(
            (a - b).abs() <= 2e-3 * a.abs(),
            "probe {k}: fixed {a} Pa, held {b} Pa"
        );
    }
    assert!(
        (v_fixed - v_held).abs() <= 0.1 * v_fixed,
        "{v_fixed} {v_held}"
    );
}

/// The flap of `cases/wave_flap.ron` rolling (its wave maker's motion) in the 1 m flume
/// without wall contact keeps every particle out of the floor and the flap for 3 s
/// (checked every 0.01 s). Before moving solids saw the still ones, a particle was inside a
/// wall at t = 2.67 s here (this test, run on the old ghosts), and in `wave_flap` at
/// h/Δx = 10 one went through the floor and left the domain at t = 9.46 s.
#[test]
fn a_rolling_flap_keeps_the_fluid_out_of_the_walls() {
    let case = short_flume(
        "WaveMaker(kind: Flap(hinge: (0.0, 0.0)), height: 0.0496, period: 1.2, depth: 0.4, ramp: 2.4)",
    );
    let (p, speed) = probe_means(case, 2.5, 3.0);
    eprintln!("rolling flap: probes {p:.1?} Pa, max speed {speed:.3e} m/s");
    assert!(speed < 1.0, "max speed {speed} m/s");
}

/// The confined dam break of `cases/dam_break_energy.ron` at Re = 1000 and H/Δx = 50: the
/// surge runs up the right wall at t √(g/H) ≈ 3. With the plain mirror-node fit
/// (`numerics.mirror_fit_bounded=false`) the fit extrapolated the run-up sheet's disorder
/// into the ghosts, one particle on the wall's face was crushed to 1.31 ρ0 at t = 0.751 s and
/// the density guard (±30 %) stopped the run (ρ ∈ [0.87, 1.20] ρ0 and 8.8 m/s before it;
/// the full tier's `completed_re1000` ledger entry). With bounded fits the run-up stays
/// within ±10 % (measured [0.943, 1.076] ρ0, 4.2 m/s; without the half-range margin of
/// `BOUND_MARGIN` it was [0.978, 1.026]).
#[test]
fn a_run_up_along_a_wall_stays_weakly_compressible() {
    let mut case = Case::load(workspace().join("cases/dam_break_energy.ron")).unwrap();
    for (k, v) in [
        ("physics.nu", "1.4557e-3"),
        ("resolution", "50"),
        ("end_time", "0.8"),
        ("output.energy", "None"),
        ("numerics.mirror_fit_bounded", "true"),
    ] {
        case.set(k, v).unwrap();
    }
    let mut sim = Simulation::new(case.build().unwrap(), false).unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    while sim.time() < 0.8 - 1e-12 {
        let t = (sim.time() + 0.01).min(0.8);
        sim.advance_to(t)
            .unwrap_or_else(|e| panic!("stopped near t = {t} s: {e}"));
        for &r in &sim.fluid().particles().rho {
            lo = lo.min(r);
            hi = hi.max(r);
        }
    }
    eprintln!("run-up at Re = 1000, H/Δx = 50: ρ ∈ [{lo:.1}, {hi:.1}] kg/m³ to t = 0.8 s");
    assert!(lo > 900.0 && hi < 1100.0, "ρ ∈ [{lo}, {hi}]");
}
