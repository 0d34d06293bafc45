//! Unit tests of loading, checking, overriding and building cases, and of the writers.

use super::*;
use std::path::PathBuf;

/// A non-convex simple polygon, an "L" of 2 m × 2 m.
const L_SHAPE: [(f64, f64); 6] = [
    (0.0, 0.0),
    (2.0, 0.0),
    (2.0, 1.0),
    (1.0, 1.0),
    (1.0, 2.0),
    (0.0, 2.0),
];

fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../cases")
}

fn load(name: &str) -> Case {
    Case::load(cases_dir().join(name)).unwrap_or_else(|e| panic!("{e}"))
}

fn text(name: &str) -> String {
    std::fs::read_to_string(cases_dir().join(name)).unwrap()
}

/// The elliptic-patch file with `from` replaced by `to` (which must occur).
fn patched(from: &str, to: &str) -> Result<Case, CaseError> {
    let t = text("elliptic_patch.ron");
    assert!(t.contains(from), "`{from}` not in the file");
    Case::from_ron_str(&t.replacen(from, to, 1), "test.ron")
}

fn err_of(from: &str, to: &str) -> (CaseError, String) {
    let e = patched(from, to).expect_err("should fail");
    let s = e.to_string();
    (e, s)
}

#[test]
fn every_case_file_loads_and_builds() {
    let mut n = 0;
    for entry in std::fs::read_dir(cases_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            let case = Case::load(&path).unwrap_or_else(|e| panic!("{e}"));
            let scene = case.build().unwrap_or_else(|e| panic!("{e}"));
            assert!(scene.derived.particles > 0, "{}", path.display());
            assert_eq!(scene.fluid.particles().len(), scene.derived.particles);
            n += 1;
        }
    }
    assert!(n >= 3, "found only {n} case files");
}

/// Above CFL 2.5 the Wendland kernel gets a warning naming the field (RK4 blew up at 2.7
/// with it); the Gaussian does not, up to the cap of 3.
#[test]
fn wendland_above_its_stable_courant_number_is_warned() {
    let mut c = load("elliptic_patch.ron");
    c.set("numerics.cfl", "2.8").unwrap();
    assert!(c.derived().unwrap().warnings.is_empty(), "Gaussian at 2.8");
    c.set("numerics.kernel", "WendlandC2").unwrap();
    c.set("numerics.h_over_dx", "1.5").unwrap();
    let w = c.derived().unwrap().warnings;
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("`numerics.cfl` = 2.8") && w[0].contains("at most 2.5"),
        "{}",
        w[0]
    );
    c.set("numerics.cfl", "2.5").unwrap();
    assert!(c.derived().unwrap().warnings.is_empty());
}

#[test]
fn elliptic_patch_derived() {
    let c = load("elliptic_patch.ron");
    let d = c.derived().unwrap();
    assert!((d.dx - 0.02).abs() < 1e-15);
    assert!((d.h - 1.33 * 0.02).abs() < 1e-15);
    assert!((d.c0 - 1000.0).abs() < 1e-9, "c0 = {}", d.c0);
    assert_eq!(d.u_max, 100.0);
    assert_eq!(d.dt_limit, "acoustic");
    assert!((d.dt - 1.33 * 0.02 / 1100.0).abs() < 1e-15);
    // Series rows every 1e-4 s = 4.14 Δt: three steps of Δt and two halves of the rest per
    // gap (the runner lands on each output time), 80 gaps.
    assert_eq!(d.steps_estimate, 80 * 5);
    assert!(d.warnings.is_empty());
    // Nodes strictly inside the unit circle on the lattice (i + 1/2) Δx.
    let mut count = 0;
    for i in 0..100 {
        for j in 0..100 {
            let (x, y) = (
                -1.0 + (i as f64 + 0.5) * 0.02,
                -1.0 + (j as f64 + 0.5) * 0.02,
            );
            if x * x + y * y < 1.0 {
                count += 1;
            }
        }
    }
    assert_eq!(d.particles, count);
    let s = c.build().unwrap();
    let p = s.fluid.particles();
    let (sx, sy): (f64, f64) = (p.x.iter().sum(), p.y.iter().sum());
    assert!(sx.abs() < 1e-9 && sy.abs() < 1e-9, "lattice not symmetric");
    // ρ = ρ0 + p/c0², m = ρ Δx².
    for i in 0..p.len() {
        let r2 = p.x[i] * p.x[i] + p.y[i] * p.y[i];
        let p0 = 1000.0 * 1e4 * (1.0 - r2) / 2.0;
        assert!((p.rho[i] - (1000.0 + p0 / 1e6)).abs() < 1e-9);
        assert!((p.m[i] - p.rho[i] * 4e-4).abs() < 1e-12);
        assert!((p.u[i] + 100.0 * p.x[i]).abs() < 1e-9);
        assert!((p.v[i] - 100.0 * p.y[i]).abs() < 1e-9);
    }
    assert_eq!(s.output.dir, PathBuf::from("out/elliptic_patch"));
    assert_eq!(s.output.series, Some(1e-4));
    assert_eq!(s.constants["A0"], 100.0);
    assert_eq!(s.constants["c0"], s.derived.c0);
    for k in ["rho0", "nu", "dx", "h", "u_max", "end_time", "L", "R"] {
        assert!(s.constants.contains_key(k), "{k}");
    }
}

#[test]
fn taylor_green_fills_the_periodic_box_exactly() {
    let c = load("taylor_green.ron");
    let s = c.build().unwrap();
    assert_eq!(s.derived.particles, 2500);
    assert!((s.derived.c0 - 10.0).abs() < 1e-12);
    let cfg = s.fluid.config();
    assert_eq!(cfg.periodic.x, Some((0.0, 1.0)));
    assert_eq!(cfg.nu, 0.01);
    let p = s.fluid.particles();
    let xmin = p.x.iter().cloned().fold(f64::INFINITY, f64::min);
    let xmax = p.x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!((xmin - 0.01).abs() < 1e-12 && (xmax - 0.99).abs() < 1e-12);
    // Zero mean momentum.
    let px: f64 = (0..p.len()).map(|i| p.m[i] * p.u[i]).sum();
    assert!(px.abs() < 1e-10);
}

/// The Taylor–Green pressure of cases/taylor_green.ron balances the steady part of the
/// momentum equation, (u·∇)u = −∇p/ρ0 (central differences of the case's own formulas).
#[test]
fn taylor_green_pressure_balances_momentum() {
    let c = load("taylor_green.ron");
    let names = c.formula_names(None);
    let o = "tg";
    let fu = formula::Formula::parse(o, "u", &c.initial.velocity.0, &names, true).unwrap();
    let fv = formula::Formula::parse(o, "v", &c.initial.velocity.1, &names, true).unwrap();
    let Pressure::Formula(pt) = &c.initial.pressure else {
        panic!()
    };
    let fp = formula::Formula::parse(o, "p", pt, &names, true).unwrap();
    let e = 1e-5;
    for &(x, y) in &[(0.1, 0.2), (0.37, 0.81), (0.6, 0.05), (0.9, 0.45)] {
        let d = |f: &formula::Formula, ax: f64, ay: f64| {
            (f.eval(x + e * ax, y + e * ay) - f.eval(x - e * ax, y - e * ay)) / (2.0 * e)
        };
        let (u, v) = (fu.eval(x, y), fv.eval(x, y));
        let adv_x = u * d(&fu, 1.0, 0.0) + v * d(&fu, 0.0, 1.0);
        let adv_y = u * d(&fv, 1.0, 0.0) + v * d(&fv, 0.0, 1.0);
        assert!((adv_x + d(&fp, 1.0, 0.0)).abs() < 1e-6, "x at ({x}, {y})");
        assert!((adv_y + d(&fp, 0.0, 1.0)).abs() < 1e-6, "y at ({x}, {y})");
    }
}

#[test]
fn poisson_rectangle_solves_the_poisson_problem() {
    // Unit square, s = 1: centre value −0.0736713… (the torsion function of the square).
    let pc = poisson_rectangle(1.0, 1.0, 1.0, 199, 0.5, 0.5);
    assert!((pc + 0.073_671_3).abs() < 2e-6, "centre {pc}");
    // ∇²p = s inside, p = 0 on the sides, for a 2 × 1 rectangle.
    let (lx, ly, s) = (2.0, 1.0, 3.0);
    let p = |x: f64, y: f64| poisson_rectangle(s, lx, ly, 199, x, y);
    let e = 1e-3;
    for &(x, y) in &[(1.0, 0.5), (0.5, 0.3), (1.5, 0.7)] {
        let lap = (p(x + e, y) + p(x - e, y) + p(x, y + e) + p(x, y - e) - 4.0 * p(x, y)) / (e * e);
        assert!((lap - s).abs() < 1e-2 * s, "∇²p = {lap} at ({x}, {y})");
    }
    for &(x, y) in &[(0.0, 0.4), (2.0, 0.4), (0.7, 0.0), (0.7, 1.0)] {
        assert!(p(x, y).abs() < 1e-12);
    }
}

#[test]
fn rotating_square_pressure_and_speed() {
    let s = load("rotating_square.ron").build().unwrap();
    let p = s.fluid.particles();
    let cfg = s.fluid.config();
    let d = &s.derived;
    // max |u0| = ω × distance of the corner nodes from the centre.
    let corner = (0.49f64 * 0.49 * 2.0).sqrt();
    assert!((d.u_max - corner).abs() < 1e-12, "u_max {}", d.u_max);
    // Centre pressure ≈ −0.0736713 s L², s = 2ρ0ω² = 2000 Pa/m².
    let (mut pmin, mut pmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for &r in &p.rho {
        let q = cfg.pressure(r);
        pmin = pmin.min(q);
        pmax = pmax.max(q);
    }
    assert!(pmax < 0.0, "pressure must be negative inside");
    assert!((pmin + 0.0736713 * 2000.0).abs() < 1.0, "p_min {pmin}");
    assert!((d.c0 - 10.0 * d.u_max.max((-pmin / 1000.0).sqrt())).abs() < 1e-9);
    // Angular momentum about the centre: Σ m ω r² with the sign of the rotation (clockwise).
    let lz: f64 = (0..p.len())
        .map(|i| p.m[i] * ((p.x[i] - 0.5) * p.v[i] - (p.y[i] - 0.5) * p.u[i]))
        .sum();
    assert!(lz < 0.0);
}

#[test]
fn overlapping_regions_do_not_duplicate_and_polygons_accept_both_orientations() {
    let base = text("rotating_square.ron")
        .replace(
            "PoissonRectangle(source: \"2*rho0*omega^2\", terms: 99)",
            "Formula(\"0\")",
        )
        .replace("u_max: None", "u_max: Some(1.0)");
    let with = |fluid: &str| {
        let t = base.replace(
            "fluid: [Rectangle(min: (0.0, 0.0), max: (1.0, 1.0))]",
            fluid,
        );
        Case::from_ron_str(&t, "t")
            .unwrap()
            .derived()
            .unwrap()
            .particles
    };
    let one = with("fluid: [Rectangle(min: (0.0, 0.0), max: (1.0, 1.0))]");
    assert_eq!(one, 2500);
    let two = with(
        "fluid: [Rectangle(min: (0.0, 0.0), max: (0.6, 1.0)), \
         Rectangle(min: (0.4, 0.0), max: (1.0, 1.0))]",
    );
    assert_eq!(two, 2500);
    let ccw = with("fluid: [Polygon(vertices: [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])]");
    let cw = with("fluid: [Polygon(vertices: [(0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)])]");
    assert_eq!(ccw, 2500);
    assert_eq!(cw, 2500);
    let tri = with("fluid: [Polygon(vertices: [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)])]");
    // Nodes (i+½, j+½) Δx strictly below the diagonal: i + j + 1 < 50.
    assert_eq!(tri, (0..50).map(|i| 49 - i).sum::<usize>());
}

#[test]
fn polygon_contains_is_strict() {
    let sq = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
    assert!(polygon_contains(&sq, 0.5, 0.5));
    assert!(!polygon_contains(&sq, 1.0, 0.5));
    assert!(!polygon_contains(&sq, 0.5, 0.0));
    assert!(!polygon_contains(&sq, 1.5, 0.5));
    // A non-convex "L".
    let l = L_SHAPE;
    assert!(polygon_contains(&l, 0.5, 1.5));
    assert!(!polygon_contains(&l, 1.5, 1.5));
}

#[test]
fn value_checks_name_field_value_and_fix() {
    let cases: &[(&str, &str, &str, &str)] = &[
        ("rho0: 1000.0", "rho0: 0.0", "physics.rho0", "give ρ0"),
        ("nu: 0.0", "nu: -1.0", "physics.nu", "≥ 0"),
        (
            "length: 1.0",
            "length: -1.0",
            "resolution.length",
            "give the length",
        ),
        (
            "divisions: 50",
            "divisions: 0",
            "resolution.divisions",
            "divisions ≥ 1",
        ),
        (
            "h_over_dx: 1.33",
            "h_over_dx: 0.5",
            "numerics.h_over_dx",
            "1.33",
        ),
        ("delta: 0.1", "delta: -0.1", "numerics.delta", "0.1"),
        ("cfl: 1.0", "cfl: 0.0", "numerics.cfl", "1.0 for RK4"),
        ("cfl: 1.0", "cfl: 3.5", "numerics.cfl", "1.0 for RK4"),
        ("c0: None", "c0: Some(-5.0)", "numerics.c0", "c0: None"),
        (
            "u_max: Some(100.0)",
            "u_max: Some(0.0)",
            "numerics.u_max",
            "None to derive",
        ),
        ("end_time: 0.008", "end_time: -1.0", "end_time", "duration"),
        (
            "series: Some(1e-4)",
            "series: Some(0.0)",
            "output.series",
            "interval",
        ),
        (
            "frames: Some(1e-3)",
            "frames: Some(-1.0)",
            "output.frames",
            "interval",
        ),
        (
            "fluid: [Circle(centre: (0.0, 0.0), radius: 1.0)]",
            "fluid: []",
            "`fluid`",
            "add a region",
        ),
        (
            "periodic_x: None",
            "periodic_x: Some((1.0, 0.0))",
            "domain.periodic_x",
            "lo < hi",
        ),
        (
            "bounds: Some(((-3.0, -3.0), (3.0, 3.0)))",
            "bounds: Some(((3.0, -3.0), (-3.0, 3.0)))",
            "domain.bounds",
            "xmin < xmax",
        ),
        (
            "bounds: Some(((-3.0, -3.0), (3.0, 3.0)))",
            "bounds: Some(((-0.5, -3.0), (3.0, 3.0)))",
            "fluid[0]",
            "enlarge domain.bounds",
        ),
        ("radius: 1.0", "radius: 0.0", "fluid[0]", "radius > 0"),
        (
            "\"R\": 1.0",
            "\"R\": 1.0, \"rho0\": 3.0",
            "constants.rho0",
            "built-ins",
        ),
        ("c0: None", "c0: Some(1001.0)", "numerics.c0", ""),
    ];
    for &(from, to, field, fix) in cases {
        if to.contains("1001.0") {
            // c0 = 1001 ≥ 10 U_max is fine and the pressure deviation is 0.5 %: no error.
            assert!(patched(from, to).is_ok());
            continue;
        }
        let (e, s) = err_of(from, to);
        assert!(matches!(e, CaseError::Invalid { .. }), "{to}: {s}");
        assert!(s.contains(field), "{to}: `{field}` not in {s}");
        assert!(s.contains(fix), "{to}: `{fix}` not in {s}");
        assert!(s.starts_with("test.ron: "), "{s}");
    }
}

#[test]
fn c0_and_pressure_checks() {
    let (e, s) = err_of("c0: None", "c0: Some(500.0)");
    assert!(matches!(e, CaseError::Invalid { .. }));
    assert!(
        s.contains("numerics.c0") && s.contains("raise c0 to ≥ 1000"),
        "{s}"
    );
    // c0 = 1000 but u_max small: the pressure p0 = 5e6 Pa → 0.5 %: fine; with A0 = 200 the
    // pressure is 2e7 Pa → 2 % at c0 = 1000.
    let t = text("elliptic_patch.ron")
        .replace("c0: None", "c0: Some(2000.0)")
        .replace("u_max: Some(100.0)", "u_max: Some(200.0)")
        .replace("\"A0\": 100.0", "\"A0\": 200.0");
    assert!(Case::from_ron_str(&t, "t").is_ok());
    let t = t.replace("\"A0\": 200.0", "\"A0\": 400.0");
    let s = Case::from_ron_str(&t, "t").unwrap_err().to_string();
    assert!(
        s.contains("initial.pressure") && s.contains("raise c0"),
        "{s}"
    );
    // At rest without gravity and no u_max: no speed scale.
    let t = text("elliptic_patch.ron")
        .replace("u_max: Some(100.0)", "u_max: None")
        .replace("(\"-A0*x\", \"A0*y\")", "(\"0\", \"0\")");
    let s = Case::from_ron_str(&t, "t").unwrap_err().to_string();
    assert!(
        s.contains("numerics.u_max") && s.contains("state numerics.u_max"),
        "{s}"
    );
    // With gravity U_max = √(2 g H), H = 2 m here (the fluid at rest: the patch's 100 m/s
    // would be above c0/10).
    let t = text("elliptic_patch.ron")
        .replace("u_max: Some(100.0)", "u_max: None")
        .replace("(\"-A0*x\", \"A0*y\")", "(\"0\", \"0\")")
        .replace("gravity: (0.0, 0.0)", "gravity: (0.0, -9.81)");
    let d = Case::from_ron_str(&t, "t").unwrap().derived().unwrap();
    assert!((d.u_max - (2.0f64 * 9.81 * 2.0).sqrt()).abs() < 1e-12);
}

#[test]
fn poisson_rectangle_needs_one_rectangle() {
    let t = text("rotating_square.ron").replace(
        "fluid: [Rectangle(min: (0.0, 0.0), max: (1.0, 1.0))]",
        "fluid: [Circle(centre: (0.5, 0.5), radius: 0.5)]",
    );
    let s = Case::from_ron_str(&t, "t").unwrap_err().to_string();
    assert!(
        s.contains("initial.pressure") && s.contains("one Rectangle"),
        "{s}"
    );
    let t = text("rotating_square.ron").replace("2*rho0*omega^2", "2*rho0*x");
    let s = Case::from_ron_str(&t, "t").unwrap_err().to_string();
    assert!(
        s.contains("initial.pressure.source") && s.contains("constant"),
        "{s}"
    );
}

/// Wave-maker motions: the stroke follows from the target height (cases/wave_maker.ron keeps
/// the stroke S = 0.04 m it had before), the flap rolls about its hinge, and every bad value is
/// refused with its field, value and fix.
#[test]
fn wave_maker_motion_and_checks() {
    const PISTON: &str =
        "WaveMaker(kind: Piston, height: 0.0496, period: 1.2, depth: 0.4, ramp: 2.4)";
    let t = text("wave_maker.ron");
    assert!(
        t.contains(PISTON),
        "the piston motion of wave_maker.ron changed"
    );
    // After the ramp, a quarter period in: the piston is at +S/2 = 0.0200 m (Biesel, kh = 1.298).
    let scene = Case::from_ron_str(&t, "wm.ron").unwrap().build().unwrap();
    let walls = scene.walls.as_ref().unwrap();
    let d = walls.frame_at(0, 2.4 + 0.3).translation.vector;
    assert!((d.x - 0.0200).abs() < 2e-5 && d.y == 0.0, "{d}");
    // The flap of wave_flap.ron turns clockwise about its hinge first (its top towards +x).
    let f = load("wave_flap.ron").build().unwrap();
    let w = f.walls.as_ref().unwrap();
    let b = w.solids().iter().position(|s| s.name == "flap").unwrap();
    let frame = w.frame_at(b, 2.4 + 0.3);
    let hinge = frame * nalgebra::Point2::new(0.0, 0.0);
    let top = frame * nalgebra::Point2::new(0.0, 0.4);
    assert!(hinge.coords.norm() < 1e-12 && top.x > 0.03, "{hinge} {top}");

    let bad = |to: &str| {
        let e = Case::from_ron_str(&t.replacen(PISTON, to, 1), "wm.ron").expect_err(to);
        (e.to_string(), e)
    };
    let m = "solids[0].motion";
    let cases: &[(&str, String, &str, &str)] = &[
        (
            "WaveMaker(kind: Piston, height: 0.0, period: 1.2, depth: 0.4)",
            format!("{m}.height"),
            "positive",
            "give the target wave height",
        ),
        (
            "WaveMaker(kind: Piston, height: 0.05, period: -1.2, depth: 0.4)",
            format!("{m}.period"),
            "positive",
            "give the wave period",
        ),
        (
            "WaveMaker(kind: Piston, height: 0.05, period: 1.2, depth: 0.0)",
            format!("{m}.depth"),
            "positive",
            "still-water depth",
        ),
        (
            "WaveMaker(kind: Piston, height: 0.05, period: 1.2, depth: 0.4, ramp: -1.0)",
            format!("{m}.ramp"),
            "≥ 0",
            "ramp duration",
        ),
        (
            "WaveMaker(kind: Piston, height: 0.3, period: 1.2, depth: 0.4)",
            format!("{m}.height"),
            "breaking limit H_max = 0.142 λ tanh kh = 0.2368 m",
            "longer period or deeper water",
        ),
        (
            "WaveMaker(kind: Flap(hinge: (0.0, 0.4)), height: 0.05, period: 1.2, depth: 0.4)",
            format!("{m}.kind.hinge"),
            "still-water level",
            "put the hinge below the water",
        ),
        (
            "WaveMaker(kind: Flap(hinge: (0.0, -0.1)), height: 0.05, period: 1.2, depth: 0.4)",
            format!("{m}.kind.hinge"),
            "below the floor",
            "put the hinge on the floor",
        ),
    ];
    for (to, field, problem, fix) in cases {
        let (s, e) = bad(to);
        assert!(matches!(e, CaseError::Invalid { .. }), "{to}: {s}");
        assert!(s.contains(field.as_str()), "{to}: `{field}` not in {s}");
        assert!(s.contains(problem), "{to}: `{problem}` not in {s}");
        assert!(s.contains(fix), "{to}: `{fix}` not in {s}");
    }
    // The value is named too.
    assert!(bad(cases[4].0).0.contains("0.3"));
    // No gravity, no dispersion relation.
    let s = Case::from_ron_str(
        &t.replace("gravity: (0.0, -9.81)", "gravity: (0.0, 0.0)"),
        "wm",
    )
    .unwrap_err()
    .to_string();
    assert!(
        s.contains("physics.gravity") && s.contains("needs gravity"),
        "{s}"
    );
    // Unknown fields are refused by the schema.
    for to in [
        "WaveMaker(kind: Piston, height: 0.05, period: 1.2, depth: 0.4, stroke: 0.04)",
        "WaveMaker(kind: Flap(pivot: (0.0, 0.0)), height: 0.05, period: 1.2, depth: 0.4)",
    ] {
        let (s, e) = bad(to);
        assert!(matches!(e, CaseError::Schema { .. }), "{to}: {s}");
    }
}

#[test]
fn parse_errors_carry_position_and_kind() {
    let e = patched("end_time: 0.008", "end_tme: 0.008").unwrap_err();
    assert!(matches!(e, CaseError::Schema { .. }), "{e}");
    let s = e.to_string();
    assert!(s.contains("end_tme") && s.contains(SCHEMA_FIX), "{s}");
    let CaseError::Schema { line, .. } = e else {
        unreachable!()
    };
    assert!(line > 1);
    let e = patched("end_time: 0.008,", "").unwrap_err();
    assert!(matches!(e, CaseError::Schema { .. }) && e.to_string().contains("end_time"));
    let e = patched("cfl: 1.0,", "cfl: 1.0,,").unwrap_err();
    assert!(matches!(e, CaseError::Syntax { .. }), "{e}");
    let e = patched("kernel: Gaussian", "kernel: Gauss").unwrap_err();
    assert!(matches!(e, CaseError::Schema { .. }) && e.to_string().contains("Gauss"));
    let e = Case::load("/nonexistent/x.ron").unwrap_err();
    assert!(matches!(e, CaseError::Read { .. }));
    assert!(e.to_string().starts_with("/nonexistent/x.ron: "));
}

/// A whole-number field written with a fraction is named, with its value (ron alone says
/// "Expected comma" at the `.`; issue 16).
#[test]
fn a_fraction_in_a_whole_number_field_is_named() {
    let (e, s) = err_of("divisions: 50", "divisions: 10.5");
    assert!(matches!(e, CaseError::Schema { .. }), "{s}");
    assert!(
        s.contains("`divisions` takes a whole number, got 10.5") && s.contains("e.g. 10"),
        "{s}"
    );
    let (_, s) = err_of("divisions: 50", "divisions: 1.5e1");
    assert!(s.contains("got 1.5e1"), "{s}");
    // A float field keeps its fraction; other syntax errors keep ron's wording.
    assert!(patched("cfl: 1.0", "cfl: 1.5").is_ok());
    let (e, s) = err_of("cfl: 1.0,", "cfl: 1.0,,");
    assert!(
        matches!(e, CaseError::Syntax { .. }) && !s.contains("whole number"),
        "{s}"
    );
}

/// A UTF-8 byte-order mark before the case is skipped (issue 16: it gave "Expected opening
/// `(`").
#[test]
fn a_byte_order_mark_is_skipped() {
    let t = text("elliptic_patch.ron");
    let with = Case::from_ron_str(&format!("\u{feff}{t}"), "bom.ron").unwrap();
    let without = Case::from_ron_str(&t, "bom.ron").unwrap();
    assert_eq!(with, without);
}

#[test]
fn set_overrides_and_rechecks() {
    let mut c = load("elliptic_patch.ron");
    c.set("resolution", "25").unwrap();
    assert_eq!(c.resolution.divisions, 25);
    assert!((c.dx() - 0.04).abs() < 1e-15);
    c.set("resolution.divisions", "20").unwrap();
    c.set("resolution.length", "2.0").unwrap();
    assert!((c.dx() - 0.1).abs() < 1e-15);
    c.set("end_time", "0.004").unwrap();
    c.set("physics.nu", "1e-3").unwrap();
    c.set("physics.rho0", "998").unwrap();
    c.set("numerics.h_over_dx", "2").unwrap();
    c.set("numerics.kernel", "WendlandC2").unwrap();
    assert_eq!(c.numerics.kernel, Kernel::WendlandC2);
    c.set("numerics.delta", "0").unwrap();
    c.set("numerics.cfl", "0.5").unwrap();
    c.set("numerics.c0", "2000").unwrap();
    assert_eq!(c.numerics.c0, Some(2000.0));
    c.set("numerics.c0", "None").unwrap();
    c.set("numerics.c0", "Some(1500)").unwrap();
    c.set("numerics.u_max", "120").unwrap();
    c.set("numerics.background_pressure", "10").unwrap();
    c.set("output.dir", "out/x").unwrap();
    assert_eq!(c.output.dir, PathBuf::from("out/x"));
    c.set("output.series", "None").unwrap();
    c.set("output.frames", "0.002").unwrap();
    assert_eq!(c.output.frames, Some(0.002));
    c.set("constants.A0", "110").unwrap();
    assert_eq!(c.constants["A0"], 110.0);

    let e = c.set("numerics.foo", "1").unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, CaseError::Set { .. }));
    assert!(
        s.contains("unknown key") && s.contains("numerics.cfl") && s.contains("constants.NAME")
    );
    let e = c.set("numerics.cfl", "fast").unwrap_err();
    assert!(matches!(e, CaseError::Set { .. }));
    assert!(e.to_string().contains("numerics.cfl=fast"), "{e}");
    let e = c.set("resolution", "1.5").unwrap_err();
    assert!(e.to_string().contains("whole number"), "{e}");
    let e = c.set("numerics.kernel", "Cubic").unwrap_err();
    assert!(e.to_string().contains("WendlandC2"), "{e}");
    let e = c.set("numerics.density_gradient", "Lazy").unwrap_err();
    assert!(
        e.to_string().contains("EveryStage") && e.to_string().contains("StepStart"),
        "{e}"
    );
    // A value that parses but fails the checks.
    let e = c.set("numerics.h_over_dx", "5").unwrap_err();
    assert!(matches!(e, CaseError::Invalid { .. }) && e.to_string().contains("h_over_dx"));
}

/// `numerics.density_gradient` reaches the fluid: every stage by default, once per step when
/// asked (from the RON field or `--set`).
#[test]
fn density_gradient_reaches_the_fluid() {
    use marea_fluid::DensityGradient;
    let mut c = load("elliptic_patch.ron");
    c.set("resolution", "8").unwrap();
    let cfg = |c: &Case| c.build().unwrap().fluid.config().density_gradient;
    assert_eq!(cfg(&c), DensityGradient::EveryStage);
    c.set("numerics.density_gradient", "StepStart").unwrap();
    assert_eq!(cfg(&c), DensityGradient::StepStart);
    let text = std::fs::read_to_string(cases_dir().join("elliptic_patch.ron")).unwrap();
    let patched = text.replacen(
        "kernel: Gaussian,",
        "kernel: Gaussian, density_gradient: StepStart,",
        1,
    );
    assert_ne!(patched, text);
    let mut r = Case::from_ron_str(&patched, "patched").unwrap();
    r.set("resolution", "8").unwrap();
    assert_eq!(cfg(&r), DensityGradient::StepStart);
}

#[test]
fn set_all_checks_once() {
    let mut c = load("elliptic_patch.ron");
    // c0 = 300 alone would fail (10 U_max = 1000), u_max = 30 alone fails the pressure
    // check; together with A0 = 30 they are consistent.
    c.set_all([
        ("numerics.c0", "300"),
        ("numerics.u_max", "30"),
        ("constants.A0", "30"),
    ])
    .unwrap();
    assert_eq!(c.derived().unwrap().c0, 300.0);
}

#[test]
fn time_step_limit_names() {
    let mut c = load("taylor_green.ron");
    assert_eq!(c.derived().unwrap().dt_limit, "acoustic");
    c.set("physics.nu", "1.0").unwrap();
    let d = c.derived().unwrap();
    assert_eq!(d.dt_limit, "viscous");
    assert!((d.dt - 0.125 * d.h * d.h).abs() < 1e-15);
}

mod writers {
    use super::*;
    use marea_fluid::Diagnostics;
    use quick_xml::events::Event;
    use std::collections::HashMap;

    fn tmpdir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("marea-case-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    /// DataArray name → its whitespace-separated values, and the number of points.
    fn read_vtu(path: &std::path::Path) -> (usize, HashMap<String, Vec<String>>) {
        let xml = std::fs::read_to_string(path).unwrap();
        let mut r = quick_xml::Reader::from_str(&xml);
        let mut arrays = HashMap::new();
        let mut current: Option<String> = None;
        let mut points = 0;
        loop {
            match r.read_event().unwrap() {
                Event::Start(e) => {
                    if e.name().as_ref() == b"Piece" {
                        let a = e.try_get_attribute("NumberOfPoints").unwrap().unwrap();
                        points = a.unescape_value().unwrap().parse().unwrap();
                    }
                    if e.name().as_ref() == b"DataArray" {
                        let a = e.try_get_attribute("Name").unwrap().unwrap();
                        let name = a.unescape_value().unwrap().to_string();
                        arrays.insert(name.clone(), Vec::new());
                        current = Some(name);
                    }
                }
                Event::Text(t) => {
                    if let Some(name) = &current {
                        let text = t.decode().unwrap();
                        arrays
                            .get_mut(name)
                            .unwrap()
                            .extend(text.split_whitespace().map(String::from));
                    }
                }
                Event::End(e) if e.name().as_ref() == b"DataArray" => current = None,
                Event::Eof => break,
                _ => {}
            }
        }
        (points, arrays)
    }

    #[test]
    fn vtu_reads_back() {
        let scene = load("elliptic_patch.ron").build().unwrap();
        let dir = tmpdir("vtu");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.vtu");
        let p = scene.fluid.particles();
        let cfg = scene.fluid.config();
        output::write_vtu(&path, p, cfg, 0.25).unwrap();
        let (n, a) = read_vtu(&path);
        assert_eq!(n, p.len());
        for name in [
            "rho",
            "p",
            "velocity",
            "e",
            "id",
            "Points",
            "connectivity",
            "offsets",
            "types",
            "TimeValue",
        ] {
            assert!(a.contains_key(name), "{name}");
        }
        assert_eq!(a["rho"].len(), n);
        assert_eq!(a["velocity"].len(), 3 * n);
        assert_eq!(a["Points"].len(), 3 * n);
        assert_eq!(a["TimeValue"], vec!["2.5e-1".to_string()]);
        for i in [0, n / 2, n - 1] {
            let rho: f64 = a["rho"][i].parse().unwrap();
            assert_eq!(rho, p.rho[i], "full precision");
            let pr: f64 = a["p"][i].parse().unwrap();
            assert_eq!(pr, cfg.pressure(p.rho[i]));
            let x: f64 = a["Points"][3 * i].parse().unwrap();
            let v: f64 = a["velocity"][3 * i + 1].parse().unwrap();
            assert_eq!((x, v), (p.x[i], p.v[i]));
            assert_eq!(a["Points"][3 * i + 2], "0");
            assert_eq!(a["id"][i].parse::<u32>().unwrap(), p.id[i]);
            assert_eq!(a["types"][i], "1");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn frames_and_collection() {
        let scene = load("taylor_green.ron").build().unwrap();
        let dir = tmpdir("frames");
        let mut w = output::FrameWriter::create(&dir).unwrap();
        let f0 = w.write(&scene.fluid).unwrap();
        let f1 = w.write(&scene.fluid).unwrap();
        assert_eq!(f0.file_name().unwrap(), "frame_00000.vtu");
        assert_eq!(f1.file_name().unwrap(), "frame_00001.vtu");
        assert_eq!(w.len(), 2);
        let pvd = std::fs::read_to_string(dir.join("frames.pvd")).unwrap();
        let mut r = quick_xml::Reader::from_str(&pvd);
        let mut files = Vec::new();
        loop {
            match r.read_event().unwrap() {
                Event::Empty(e) if e.name().as_ref() == b"DataSet" => {
                    let f = e.try_get_attribute("file").unwrap().unwrap();
                    let t = e.try_get_attribute("timestep").unwrap().unwrap();
                    assert_eq!(t.unescape_value().unwrap().parse::<f64>().unwrap(), 0.0);
                    files.push(f.unescape_value().unwrap().to_string());
                }
                Event::Eof => break,
                _ => {}
            }
        }
        assert_eq!(files, ["frame_00000.vtu", "frame_00001.vtu"]);
        assert!(!dir.join("frames.pvd.tmp").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A re-run into the same folder leaves no stale frame beside its collection (issue 16);
    /// files that are not the writer's own are kept.
    #[test]
    fn a_rerun_removes_the_old_frames_only() {
        let scene = load("taylor_green.ron").build().unwrap();
        let dir = tmpdir("rerun");
        std::fs::create_dir_all(&dir).unwrap();
        for k in 0..4 {
            std::fs::write(dir.join(format!("frame_{k:05}.vtu")), "old").unwrap();
        }
        for keep in ["notes.txt", "frame_final.vtu", "series.csv"] {
            std::fs::write(dir.join(keep), "mine").unwrap();
        }
        std::fs::write(dir.join("frames.pvd"), "old").unwrap();
        let mut w = output::FrameWriter::create(&dir).unwrap();
        w.write(&scene.fluid).unwrap();
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                "frame_00000.vtu",
                "frame_final.vtu",
                "frames.pvd",
                "notes.txt",
                "series.csv"
            ]
        );
        assert_ne!(
            std::fs::read_to_string(dir.join("frame_00000.vtu")).unwrap(),
            "old"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn series_reads_back() {
        let dir = tmpdir("csv");
        let path = dir.join("sub/series.csv");
        let mut w = output::SeriesWriter::create(&path).unwrap();
        let d = Diagnostics {
            particles: 3,
            mass: 1.5,
            momentum: [0.1, -0.2],
            angular_momentum: 1.0 / 3.0,
            kinetic: 2.0,
            potential: -1.0,
            compressible: 1e-300,
            internal: 0.0,
            max_speed: 7.0,
            rho_range: [999.0, 1001.0],
        };
        w.write(0.0, 1e-4, &d).unwrap();
        // Flushed: readable before the writer is dropped.
        let mut r = csv::Reader::from_path(&path).unwrap();
        let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(header, output::SERIES_HEADER);
        assert_eq!(
            header.join(","),
            "t,dt,E_K,E_P,E_C,E_int,mass,px,py,Lz,max_speed,rho_min,rho_max"
        );
        w.write(0.5, 2e-4, &d).unwrap();
        let mut r = csv::Reader::from_path(&path).unwrap();
        let rows: Vec<Vec<f64>> = r
            .records()
            .map(|rec| rec.unwrap().iter().map(|s| s.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 2);
        assert_eq!(
            rows[1],
            vec![
                0.5,
                2e-4,
                2.0,
                -1.0,
                1e-300,
                0.0,
                1.5,
                0.1,
                -0.2,
                1.0 / 3.0,
                7.0,
                999.0,
                1001.0
            ]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn writability() {
        let base = tmpdir("w");
        let dir = base.join("a/b");
        output::check_writable(&dir).unwrap();
        assert!(dir.is_dir());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "probe removed");
        let cargo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml/out");
        let e = output::check_writable(&cargo).unwrap_err();
        assert!(matches!(e, CaseError::Output { .. }));
        let s = e.to_string();
        assert!(
            s.contains("output.dir") && s.contains("--set output.dir="),
            "{s}"
        );
        // `marea check` creates nothing (issue 16): a missing folder is checked through its
        // nearest existing ancestor.
        let missing = base.join("c/d");
        assert!(!output::check_creatable(&missing).unwrap());
        assert!(!base.join("c").exists());
        assert!(output::check_creatable(&dir).unwrap());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "probe removed");
        let e = output::check_creatable(&cargo).unwrap_err().to_string();
        assert!(e.contains("Cargo.toml is not a folder"), "{e}");
        std::fs::remove_dir_all(&base).unwrap();
    }
}

/// A tabulated motion names its field, the value and the fix: a zero scale, a missing file,
/// a file whose times go backwards.
#[test]
fn tabulated_motion_errors() {
    let origin = cases_dir().join("wave_packet_body.ron");
    let t = text("wave_packet_body.ron");
    let build = |from: &str, to: &str| -> String {
        assert!(t.contains(from), "`{from}` not in the file");
        match Case::from_ron_str(&t.replacen(from, to, 1), &origin.display().to_string()) {
            Err(e) => e.to_string(),
            Ok(case) => match case.build() {
                Err(e) => e.to_string(),
                Ok(_) => panic!("`{to}` should fail"),
            },
        }
    };
    let e = build("scale: 0.017453292519943295", "scale: 0.0");
    assert!(
        e.contains("solids[1].motion.scale") && e.contains("non-zero"),
        "{e}"
    );
    let e = build(
        "file: \"data/hadzic2005_flap_angle.csv\"",
        "file: \"data/no_such_file.csv\"",
    );
    assert!(
        e.contains("solids[1].motion.file") && e.contains("cannot read"),
        "{e}"
    );
    let dir = std::env::temp_dir().join(format!("marea_table_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("backwards.csv");
    std::fs::write(&bad, "t,q\n0,0\n1,1\n0.5,2\n").unwrap();
    let e = build(
        "file: \"data/hadzic2005_flap_angle.csv\"",
        &format!("file: {:?}", bad.display().to_string()),
    );
    assert!(e.contains("increase strictly"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The example a refused `--set` suggests is itself accepted (issue 16: `numerics.shifting`
/// suggested `=0.5`), for every key whose example is one value.
#[test]
fn the_suggested_set_value_is_accepted() {
    for key in crate::SET_KEYS {
        let mut c = load("elliptic_patch.ron");
        // (`output.dir` takes any name.)
        let Err(e) = c.set(key, "Bogus") else {
            continue;
        };
        let CaseError::Set { fix, .. } = &e else {
            panic!("{key}: {e}");
        };
        let example = fix
            .split('`')
            .nth(1)
            .and_then(|s| s.split_once('='))
            .map(|(_, v)| v.to_string())
            .unwrap_or_else(|| panic!("{key}: no example in {fix}"));
        if example.contains(' ') || key.contains("NAME") {
            continue;
        }
        let mut c = load("elliptic_patch.ron");
        if let Err(e) = c.set(key, &example) {
            assert!(
                !matches!(e, CaseError::Set { .. }),
                "{key}: its own example `{example}` is refused: {e}"
            );
        }
    }
}

/// `--set constants.X` changes a constant of the case; a name the case does not have is
/// refused with its constants and, for a mismatch of case, the right name (issue 16:
/// `constants.a0=50` was accepted and changed nothing).
#[test]
fn setting_an_unknown_constant_is_refused() {
    let mut c = load("elliptic_patch.ron");
    let e = c.set("constants.a0", "50").unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, CaseError::Set { .. }), "{s}");
    assert!(
        s.contains("no constant `a0`")
            && s.contains("A0, R")
            && s.contains("`--set constants.A0=50`"),
        "{s}"
    );
    let e = c.set("constants.speed", "1").unwrap_err().to_string();
    assert!(e.contains("add the constant to `constants`"), "{e}");
    c.set("constants.A0", "50").unwrap();
    assert_eq!(c.constants["A0"], 50.0);
}

/// A binary file is called one, not a missing file; a table with `;` or tabs says so
/// (issue 16: "give the path of an existing case file" and "no data rows").
#[test]
fn binary_case_files_and_semicolon_tables_are_named() {
    let dir = std::env::temp_dir().join(format!("marea-case-bin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bin = dir.join("bin.ron");
    std::fs::write(&bin, [0u8, 1, 2, 0xff, 0xfe]).unwrap();
    let e = Case::load(&bin).unwrap_err();
    assert!(matches!(e, CaseError::Read { .. }), "{e}");
    assert!(e.to_string().contains("not UTF-8 text"), "{e}");
    for (text, want) in [
        ("t;p\n0,1;2,5\n0,2;2,6\n", "separated by `;`"),
        ("t\tp\n0.1\t2.5\n", "separated by tabs"),
        ("t p\n0.1 2.5\n", "two numbers separated by a comma"),
    ] {
        let f = dir.join("table.csv");
        std::fs::write(&f, text).unwrap();
        let e = crate::solids::read_pairs(&f).unwrap_err();
        assert!(
            e.contains("no data rows") && e.contains(want),
            "{text:?}: {e}"
        );
    }
    let f = dir.join("good.csv");
    std::fs::write(&f, "t,p\n0.1, 2.5\n0.2,2.6\n").unwrap();
    assert_eq!(
        crate::solids::read_pairs(&f).unwrap(),
        [(0.1, 2.5), (0.2, 2.6)]
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A fluid region that lies wholly inside a solid is named with the solid (issue 16: the
/// stepper's "the particle set is inconsistent or empty (0 particles); report this").
#[test]
fn a_region_inside_a_solid_is_named() {
    let t = text("hydrostatic.ron");
    let from = "(name: \"tank\", shape: Tank(inner_min: (0.0, 0.0), inner_max: (2.0, 1.5))),";
    assert!(t.contains(from));
    let to = format!(
        "{from}\n        (name: \"block\", shape: Rectangle(min: (-0.5, -0.5), max: (2.5, 1.2))),"
    );
    let e = Case::from_ron_str(&t.replacen(from, &to, 1), "covered.ron").unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, CaseError::Invalid { .. }), "{s}");
    assert!(
        s.contains("`fluid[0]`") && s.contains("inside a solid") && s.contains("`block`"),
        "{s}"
    );
}

/// An initial flow faster than the speed scale that sets c0 is refused before the run
/// (issue 16: it ended as "particle 117 left the domain").
#[test]
fn an_initial_speed_above_u_max_is_refused() {
    let mut c = load("elliptic_patch.ron");
    // c0 = 10 max(U_max, √(p_max/ρ0)) ≈ 707 m/s (p_max on the lattice): the patch's 100 m/s
    // is above c0/10.
    let e = c.set("numerics.u_max", "Some(1.0)").unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, CaseError::Invalid { .. }), "{s}");
    assert!(
        s.contains("`initial.velocity`")
            && s.contains("above c0/10 = 7.0704e1 m/s (U_max = 1.0000e0 m/s)")
            && s.contains("state numerics.u_max: Some("),
        "{s}"
    );
    // At the scale of the flow it runs.
    let mut c = load("elliptic_patch.ron");
    let top = c.derived().unwrap().u_max;
    c.set("numerics.u_max", &format!("Some({top})")).unwrap();
}

/// Probes and gauges outside `domain.bounds` are refused (issue 16: accepted, a probe column
/// of NaN).
#[test]
fn probes_and_gauges_outside_the_domain_are_refused() {
    let t = text("dam_break.ron");
    for (from, to, field) in [
        ("at: (3.2196, 0.12)", "at: (4.2196, 0.12)", "`probes[0].at`"),
        (
            "x: 3.0196, y_range: (0.0, 1.8)",
            "x: 5.0, y_range: (0.0, 1.8)",
            "`gauges[0]`",
        ),
        (
            "x: 3.0196, y_range: (0.0, 1.8)",
            "x: 3.0196, y_range: (2.5, 3.0)",
            "`gauges[0]`",
        ),
    ] {
        assert!(t.contains(from), "{from}");
        let e = Case::from_ron_str(&t.replacen(from, to, 1), "t").unwrap_err();
        let s = e.to_string();
        assert!(
            matches!(e, CaseError::Invalid { .. })
                && s.contains(field)
                && s.contains("outside domain.bounds")
                && s.contains("enlarge domain.bounds"),
            "{to}: {s}"
        );
    }
    // On the boundary is inside.
    // (The origin places the reference data.)
    let origin = cases_dir().join("dam_break.ron");
    let on = t.replacen("at: (3.2196, 0.12)", "at: (3.8, 0.12)", 1);
    Case::from_ron_str(&on, origin.to_str().unwrap()).unwrap();
}

/// The mirror-fit threshold is refused outside (0, 0.25), naming the field and the fix; the
/// default is 10⁻³ and `--set` reaches it.
#[test]
fn mirror_fit_threshold_out_of_range_is_refused() {
    let mut c = load("hydrostatic.ron");
    assert_eq!(c.numerics.mirror_fit_min_det, 1e-3);
    c.set("numerics.mirror_fit_min_det", "3e-3").unwrap();
    assert_eq!(c.numerics.mirror_fit_min_det, 3e-3);
    for bad in ["0", "0.3", "-1e-3"] {
        let e = c
            .set("numerics.mirror_fit_min_det", bad)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("numerics.mirror_fit_min_det") && e.contains("use the default 1e-3"),
            "{bad}: {e}"
        );
    }
}

/// Bounded mirror-node fits are off by default and `--set` turns them on; a value that is
/// not a boolean is refused, naming the field.
#[test]
fn bounded_mirror_fits_are_an_option_off_by_default() {
    let mut c = load("hydrostatic.ron");
    assert!(!c.numerics.mirror_fit_bounded);
    c.set("numerics.mirror_fit_bounded", "true").unwrap();
    assert!(c.numerics.mirror_fit_bounded);
    let e = c
        .set("numerics.mirror_fit_bounded", "yes")
        .unwrap_err()
        .to_string();
    assert!(e.contains("numerics.mirror_fit_bounded"), "{e}");
    // The file that takes it says so.
    assert!(load("dam_break_energy.ron").numerics.mirror_fit_bounded);
}

/// A gauge mounted on a solid that does not exist is refused, naming the field, the value
/// and the solids there are.
#[test]
fn gauge_on_an_unknown_solid_is_refused() {
    let t = text("sloshing_shallow.ron");
    let from = "solid: Some(\"tank\")";
    assert!(t.contains(from));
    let e = Case::from_ron_str(&t.replacen(from, "solid: Some(\"tnak\")", 1), "t").unwrap_err();
    let s = e.to_string();
    assert!(
        matches!(e, CaseError::Invalid { .. })
            && s.contains("`gauges[0].solid`")
            && s.contains("\"tnak\"")
            && s.contains("[\"tank\"]"),
        "{s}"
    );
}

/// A case that needs more memory than is available is refused naming the memory and a
/// resolution; that resolution's own estimate fits in 90 % of what is available, and is not
/// far below it.
#[test]
fn a_case_larger_than_the_memory_is_refused_with_a_resolution_that_fits() {
    let mut c = load("elliptic_patch.ron");
    c.set("resolution", "400").unwrap();
    let need = c.derived().unwrap().memory;
    assert!(
        need.particles > 4e5 && need.bytes > need.particles * 400.0,
        "{need:?}"
    );
    let avail = need.bytes / 3.0;
    let e = c
        .check_memory(&need, avail)
        .expect_err("needs 3× what is available");
    let msg = e.to_string();
    assert!(msg.contains("`resolution.divisions` = 400"), "{msg}");
    assert!(msg.contains("the run needs about"), "{msg}");
    let fits: u32 = msg
        .rsplit("--set resolution=")
        .next()
        .and_then(|t| t.trim_end_matches(')').parse().ok())
        .unwrap_or_else(|| panic!("no resolution in: {msg}"));
    c.set("resolution", &fits.to_string()).unwrap();
    let m = c.derived().unwrap().memory;
    assert!(
        m.bytes <= 0.9 * avail,
        "{fits}: {} B > 0.9 × {avail} B",
        m.bytes
    );
    assert!(
        m.bytes >= 0.75 * avail,
        "{fits}: {} B, far below {avail} B",
        m.bytes
    );
    assert!(c.check_memory(&m, avail).is_ok());
}

/// Simple polygons (convex or not, either orientation) pass; a bow tie, a vertex touching
/// another edge, a repeated vertex and a degenerate outline are named.
#[test]
fn fluid_polygons_must_be_simple() {
    use crate::check::polygon_defect;
    let l_shape = L_SHAPE;
    assert_eq!(polygon_defect(&l_shape), None);
    let mut rev = l_shape;
    rev.reverse();
    assert_eq!(polygon_defect(&rev), None);
    let bow = [(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)];
    assert!(polygon_defect(&bow).unwrap().contains("intersects itself"));
    // Vertex 3 lies on edge 0–1.
    let touch = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 0.0), (0.0, 1.0)];
    assert!(polygon_defect(&touch).unwrap().contains("cross or touch"));
    let dup = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 0.0), (0.0, 1.0)];
    assert!(polygon_defect(&dup).unwrap().contains("same point"));
    let line = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)];
    assert!(polygon_defect(&line).unwrap().contains("zero area"));
}

/// Shifting keeps the fields by default; `numerics.shifting_carries_fields: true` (or
/// `--set`) reaches the fluid's shifting parameters.
#[test]
fn shifting_carries_fields_only_when_asked() {
    let mut c = load("taylor_green.ron");
    c.set("resolution", "16").unwrap();
    assert!(!c.numerics.shifting_carries_fields);
    let carry = |c: &Case| {
        c.build()
            .unwrap()
            .fluid
            .config()
            .shifting
            .unwrap()
            .carry_fields
    };
    assert!(!carry(&c));
    c.set("numerics.shifting_carries_fields", "true").unwrap();
    assert!(carry(&c));
    let e = c
        .set("numerics.shifting_carries_fields", "no")
        .unwrap_err()
        .to_string();
    assert!(e.contains("true or false"), "{e}");
}

/// `numerics.viscous_term` defaults to Monaghan–Gingold and reaches the fluid; a bad value
/// is refused with the choices.
#[test]
fn viscous_term_reaches_the_fluid() {
    let mut c = load("hydrostatic.ron");
    let term = |c: &Case| c.build().unwrap().fluid.config().viscous_term;
    assert_eq!(term(&c), marea_fluid::ViscousTerm::MonaghanGingold);
    c.set("numerics.viscous_term", "CentralSmooth").unwrap();
    assert_eq!(term(&c), marea_fluid::ViscousTerm::CentralSmooth);
    let e = c
        .set("numerics.viscous_term", "Morris")
        .unwrap_err()
        .to_string();
    assert!(e.contains("MonaghanGingold or CentralSmooth"), "{e}");
}

/// `--set solids.NAME.shape` and `--set open_boundaries.NAME.pressure` take a RON value
/// in the case file's syntax (a sweep moves a cylinder and the outlet's reference speed with
/// them, issue 17 item 3); a solid or section the case does not have, and a value that is
/// not RON of the right type, are refused naming the key and the names there are.
#[test]
fn shapes_and_section_pressures_can_be_set() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../cases/cylinder_free_surface.ron"
    );
    let mut c = Case::load(path).unwrap();
    c.set(
        "solids.cylinder.shape",
        "Ball(centre: (0.5, 0.2), radius: 0.05)",
    )
    .unwrap();
    let cyl = c.solids.iter().find(|s| s.name == "cylinder").unwrap();
    assert_eq!(
        cyl.shape,
        crate::schema::Shape::Ball {
            centre: (0.5, 0.2),
            radius: 0.05
        }
    );
    c.set(
        "open_boundaries.outlet.pressure",
        "Absorbing(level: 0.5, depth: 0.5, speed: 2.0)",
    )
    .unwrap();
    let out = c
        .open_boundaries
        .iter()
        .find(|s| s.name == "outlet")
        .unwrap();
    assert!(
        matches!(out.pressure, crate::schema::OpenPressure::Absorbing { speed, .. } if speed == 2.0),
        "{:?}",
        out.pressure
    );
    let e = c
        .set(
            "solids.cylindre.shape",
            "Ball(centre: (0.5, 0.2), radius: 0.05)",
        )
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no solid named `cylindre`") && e.contains("bed, cylinder"),
        "{e}"
    );
    let e = c
        .set("solids.cylinder.shape", "Ball(centre: 0.5, radius: 0.05)")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("not a shape") && e.contains("Ball(centre: (0.5, 0.2)"),
        "{e}"
    );
    let e = c
        .set("open_boundaries.exit.pressure", "Fixed(0.0)")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no open boundary named `exit`") && e.contains("inlet, outlet"),
        "{e}"
    );
    // The whole case is re-checked: a cylinder moved across the inflow section is refused.
    assert!(
        c.set(
            "solids.cylinder.shape",
            "Ball(centre: (0.0, 0.2), radius: 0.05)"
        )
        .is_err()
    );
}
