//! Lattice fill, initial fields, derived quantities and the scene (SPEC §3 "Initial state").

use crate::error::{CaseError, invalid};
use crate::formula::Formula;
use crate::memory::MemoryEstimate;
use crate::schema::{Case, Pressure, Region};
use crate::{Derived, Output, Scene};
use marea_fluid::{Fluid, FluidConfig, Integrator, Particles, Periodicity};
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// Largest number of lattice nodes examined (a guard against absurd resolutions).
const MAX_NODES: f64 = 2e8;

/// Particles and fields of a case before they become a [`Fluid`].
pub(crate) struct Prepared {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub p: Vec<f64>,
    pub cfg: FluidConfig,
    pub derived: Derived,
    pub solids: Vec<crate::solids::BuiltSolid>,
    /// Corner of the fluid lattice (nodes at origin + (i + 1/2, j + 1/2) Δx).
    pub lattice_origin: [f64; 2],
    pub probe_references: Vec<Option<crate::ResolvedReference>>,
    /// The open sections with their buffers' initial state.
    pub open: Vec<crate::open::PreparedSection>,
}

/// The lattice coordinates along one direction: `start + (i + 1/2) Δx`, `i < count`.
fn axis(dx: f64, lo: f64, hi: f64, periodic: Option<(f64, f64)>) -> Vec<f64> {
    match periodic {
        Some((plo, phi)) => {
            let n = ((phi - plo) / dx).round() as usize;
            (0..n).map(|i| plo + (i as f64 + 0.5) * dx).collect()
        }
        None => {
            let n = ((hi - lo) / dx).ceil() as usize + 1;
            (0..n)
                .map(|i| lo + (i as f64 + 0.5) * dx)
                .filter(|&c| c < hi)
                .collect()
        }
    }
}

/// Pressure solving ∇²p = s in the rectangle `[0, lx] × [0, ly]` with p = 0 on its sides,
/// at `(xp, yp)` measured from the lower-left corner:
/// p = −Σ_{m,n odd ≤ terms} 16 s / (m n π² ((mπ/lx)² + (nπ/ly)²)) sin(mπx'/lx) sin(nπy'/ly)
/// (double sine series of the constant s; with s = 2ρω² the rotating-square pressure of
/// Colagrossi 2005, CASES.md §A).
pub fn poisson_rectangle(s: f64, lx: f64, ly: f64, terms: u32, xp: f64, yp: f64) -> f64 {
    PoissonSeries::new(s, lx, ly, terms).eval(xp, yp)
}

/// The double sine series of [`poisson_rectangle`] with its coefficients precomputed.
struct PoissonSeries {
    lx: f64,
    ly: f64,
    /// Odd indices 1, 3, …, ≤ terms.
    odd: Vec<f64>,
    /// a[m][n] = −16 s / (m n π² ((mπ/lx)² + (nπ/ly)²)), row-major.
    a: Vec<f64>,
}

impl PoissonSeries {
    fn new(s: f64, lx: f64, ly: f64, terms: u32) -> Self {
        let odd: Vec<f64> = (1..=terms).step_by(2).map(f64::from).collect();
        let mut a = Vec::with_capacity(odd.len() * odd.len());
        for &m in &odd {
            for &n in &odd {
                let k2 = (m * PI / lx).powi(2) + (n * PI / ly).powi(2);
                a.push(-16.0 * s / (m * n * PI * PI * k2));
            }
        }
        Self { lx, ly, odd, a }
    }

    fn eval(&self, xp: f64, yp: f64) -> f64 {
        let k = self.odd.len();
        let sx: Vec<f64> = self
            .odd
            .iter()
            .map(|&m| (m * PI * xp / self.lx).sin())
            .collect();
        let sy: Vec<f64> = self
            .odd
            .iter()
            .map(|&n| (n * PI * yp / self.ly).sin())
            .collect();
        let mut sum = 0.0;
        for i in 0..k {
            let row = &self.a[i * k..(i + 1) * k];
            let r: f64 = row.iter().zip(&sy).map(|(a, b)| a * b).sum();
            sum += sx[i] * r;
        }
        sum
    }
}

/// `v` rounded up to 4 significant digits (for the numbers suggested in fixes).
/// `v` as written in a case file, in scientific notation outside [1e-4, 1e6).
fn short(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn round_up(v: f64) -> f64 {
    if !(v > 0.0 && v.is_finite()) {
        return v;
    }
    let scale = 10f64.powi(3 - v.log10().floor() as i32);
    (v * scale).ceil() / scale
}

impl Case {
    /// Fills the lattice, evaluates the initial fields and derives c0, U_max and Δt, running
    /// every check on the way.
    pub(crate) fn prepare(&self) -> Result<Prepared, CaseError> {
        self.check_values()?;
        let o = self.origin.as_str();
        let dx = self.dx();
        let h = self.numerics.h_over_dx * dx;
        let rho0 = self.physics.rho0;
        let known = self.formula_names(self.numerics.c0);

        // Formulas first: a typo should be reported before any geometry problem.
        let fu = Formula::parse(
            o,
            "initial.velocity.0",
            &self.initial.velocity.0,
            &known,
            true,
        )?;
        let fv = Formula::parse(
            o,
            "initial.velocity.1",
            &self.initial.velocity.1,
            &known,
            true,
        )?;
        enum P {
            Formula(Formula),
            Poisson {
                series: PoissonSeries,
                lo: (f64, f64),
            },
        }
        let pressure = match &self.initial.pressure {
            Pressure::Formula(t) => {
                P::Formula(Formula::parse(o, "initial.pressure", t, &known, true)?)
            }
            Pressure::PoissonRectangle { source, terms } => {
                let f = Formula::parse(o, "initial.pressure.source", source, &known, false)?;
                let s = f.eval_checked(o, 0.0, 0.0)?;
                let rect = match self.fluid.as_slice() {
                    [Region::Rectangle { min, max }] => Some((*min, *max)),
                    _ => None,
                };
                let Some((min, max)) = rect else {
                    return Err(invalid(
                        o,
                        "initial.pressure",
                        "PoissonRectangle(..)",
                        format!(
                            "PoissonRectangle needs the fluid to be one Rectangle, it is {} \
                             region(s)",
                            self.fluid.len()
                        ),
                        "use a single Rectangle region or give the pressure as a Formula",
                    ));
                };
                if *terms == 0 {
                    return Err(invalid(
                        o,
                        "initial.pressure.terms",
                        terms,
                        "the series needs at least one term",
                        "use terms: 99",
                    ));
                }
                P::Poisson {
                    series: PoissonSeries::new(s, max.0 - min.0, max.1 - min.1, *terms),
                    lo: min,
                }
            }
        };

        // One global lattice over the bounding box of all regions.
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for r in &self.fluid {
            let (a, b) = r.bbox();
            for d in 0..2 {
                lo[d] = lo[d].min(a[d]);
                hi[d] = hi[d].max(b[d]);
            }
        }
        let per = [self.domain.periodic_x, self.domain.periodic_y];
        let nodes = [0, 1].map(|d| match per[d] {
            Some((a, b)) => (b - a) / dx,
            None => (hi[d] - lo[d]) / dx + 1.0,
        });
        if nodes[0] * nodes[1] > MAX_NODES {
            return Err(invalid(
                o,
                "resolution.divisions",
                self.resolution.divisions,
                format!(
                    "the lattice would have {:.3e} nodes (Δx = {dx} m over a {} m × {} m box)",
                    nodes[0] * nodes[1],
                    hi[0] - lo[0],
                    hi[1] - lo[1]
                ),
                "lower resolution.divisions",
            ));
        }
        let support = self.numerics.kernel.kind().support_over_h() * h;
        let solids = self.build_solids(support, dx, &known)?;
        // Memory, before the lattice is filled: the regions' area in Δx² (overlaps counted
        // twice, an upper bound), at most the lattice's nodes.
        let area: f64 = self.fluid.iter().map(Region::area).sum();
        let kind = self.numerics.kernel.kind();
        let (hdx, shifting) = (self.numerics.h_over_dx, self.numerics.shifting.is_some());
        let estimate_for = |particles: f64| {
            let ghosts: f64 = solids
                .iter()
                .map(|s| marea_boundary::GhostSet::count_bound(&s.solid, support, dx))
                .sum();
            MemoryEstimate::new(
                particles,
                ghosts,
                marea_fluid::bytes_per_particle_estimate(kind, hdx, shifting),
                marea_fluid::expected_neighbours(kind, hdx),
                self.output.frames.is_some(),
            )
        };
        let before = estimate_for((area / (dx * dx)).min(nodes[0] * nodes[1]));
        if let Some(avail) = crate::memory::available_bytes() {
            self.check_memory(&before, avail)?;
        }
        let xs = axis(dx, lo[0], hi[0], per[0]);
        let ys = axis(dx, lo[1], hi[1], per[1]);
        let lattice_origin = [0, 1].map(|d| per[d].map_or(lo[d], |(a, _)| a));
        let (mut open, u_in) = self.check_open(&known, support, dx, lattice_origin, &solids)?;
        let probe_references = self.resolve_probes(&known)?;
        let mut hit = vec![false; self.fluid.len()];
        // Per region: a node kept as fluid, and the first solid that took one of its nodes.
        let mut kept = vec![false; self.fluid.len()];
        let mut covered_by: Vec<Option<usize>> = vec![None; self.fluid.len()];
        let (mut px, mut py) = (Vec::new(), Vec::new());
        for &y in &ys {
            for &x in &xs {
                let mut inside = false;
                for (k, r) in self.fluid.iter().enumerate() {
                    if r.contains(x, y) {
                        hit[k] = true;
                        inside = true;
                    }
                }
                if !inside {
                    continue;
                }
                // Nodes inside a solid hold its ghosts, not fluid.
                let p = nalgebra::Point2::new(x, y);
                let solid = solids.iter().position(|s| s.solid.holds_node(&p, dx));
                for (k, r) in self.fluid.iter().enumerate() {
                    if r.contains(x, y) {
                        match solid {
                            None => kept[k] = true,
                            Some(b) => {
                                covered_by[k].get_or_insert(b);
                            }
                        }
                    }
                }
                if solid.is_none() {
                    px.push(x);
                    py.push(y);
                }
            }
        }
        if let Some(k) = (0..self.fluid.len()).find(|&k| hit[k] && !kept[k]) {
            let b = covered_by[k].unwrap_or(0);
            return Err(invalid(
                o,
                format!("fluid[{k}]"),
                format!("{:?}", self.fluid[k]),
                format!(
                    "every particle of this region lies inside a solid (solid `{}` among them): \
                     the region holds no fluid",
                    solids.get(b).map_or("?", |s| s.name.as_str())
                ),
                "move or shrink the solid, or place the region outside it",
            ));
        }
        if let Some(k) = hit.iter().position(|&b| !b) {
            let r = &self.fluid[k];
            return Err(invalid(
                o,
                format!("fluid[{k}]"),
                format!("{r:?}"),
                format!(
                    "this region fills no particle: it is a {} and the lattice spacing is \
                     Δx = {dx} m",
                    r.size_text()
                ),
                "enlarge the region beyond Δx or raise resolution.divisions",
            ));
        }
        let n = px.len();

        // Initial fields.
        let mut u = Vec::with_capacity(n);
        let mut v = Vec::with_capacity(n);
        let mut p = Vec::with_capacity(n);
        for i in 0..n {
            let (x, y) = (px[i], py[i]);
            u.push(fu.eval_checked(o, x, y)?);
            v.push(fv.eval_checked(o, x, y)?);
            p.push(match &pressure {
                P::Formula(f) => f.eval_checked(o, x, y)?,
                P::Poisson { series, lo } => series.eval(x - lo.0, y - lo.1),
            });
        }

        // U_max: stated, else √(2|g|H), else max |u0|.
        let (gx, gy) = self.physics.gravity;
        let g = gx.hypot(gy);
        // (An inflow's speed counts as a moving wall's.)
        let wall_speed = solids.iter().map(|s| s.speed).fold(u_in, f64::max);
        let u_max = match self.numerics.u_max {
            Some(u) => u,
            None if g > 0.0 => (2.0 * g * (hi[1] - lo[1])).sqrt().max(wall_speed),
            None => {
                let m = (0..n).map(|i| u[i].hypot(v[i])).fold(wall_speed, f64::max);
                if m == 0.0 {
                    return Err(invalid(
                        o,
                        "numerics.u_max",
                        "None",
                        "no speed scale can be derived: the fluid starts at rest, no solid \
                         moves and there is no gravity",
                        "state numerics.u_max, e.g. Some(1.0)",
                    ));
                }
                m
            }
        };
        let p_max = p.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        let c0 = match self.numerics.c0 {
            Some(c0) => {
                if c0 < 10.0 * u_max * (1.0 - 1e-12) {
                    return Err(invalid(
                        o,
                        "numerics.c0",
                        format!("Some({c0})"),
                        format!(
                            "c0 must be at least 10 U_max = {} m/s (U_max = {u_max} m/s) to keep \
                             |ρ − ρ0| < 1 % ρ0 (SPEC §1)",
                            10.0 * u_max
                        ),
                        format!(
                            "raise c0 to ≥ {} or set c0: None to derive it",
                            round_up(10.0 * u_max)
                        ),
                    ));
                }
                c0
            }
            None => 10.0 * u_max.max((p_max / rho0).sqrt()),
        };
        let dev = p_max / (c0 * c0);
        if dev > 0.01 * rho0 * (1.0 + 1e-9) {
            let value = match &self.initial.pressure {
                Pressure::Formula(t) => format!("Formula({t:?})"),
                Pressure::PoissonRectangle { source, terms } => {
                    format!("PoissonRectangle(source: {source:?}, terms: {terms})")
                }
            };
            return Err(invalid(
                o,
                "initial.pressure",
                value,
                format!(
                    "the largest initial |p| = {p_max} Pa gives |ρ − ρ0| = {dev} kg/m³ = {} % of \
                     ρ0 with c0 = {c0} m/s, above 1 %",
                    100.0 * dev / rho0
                ),
                format!(
                    "raise c0 to ≥ {} m/s (numerics.c0) or set c0: None to derive it",
                    round_up(10.0 * (p_max / rho0).sqrt())
                ),
            ));
        }
        // The initial flow must stay within the weakly-compressible range the sound speed is
        // chosen for (SPEC §1: c0 ≥ 10 U_max, Mach ≤ 0.1).
        if let Some(i) = (0..n).max_by(|&a, &b| u[a].hypot(v[a]).total_cmp(&u[b].hypot(v[b])))
            && u[i].hypot(v[i]) > 0.1 * c0 * (1.0 + 1e-9)
        {
            let s0 = u[i].hypot(v[i]);
            return Err(invalid(
                o,
                "initial.velocity",
                format!("{:?}", self.initial.velocity),
                format!(
                    "the initial speed reaches {s0:.4e} m/s at ({:.4e}, {:.4e}) m, above c0/10 = \
                     {:.4e} m/s (U_max = {u_max:.4e} m/s): the Mach number would exceed 0.1 \
                     (SPEC §1)",
                    px[i],
                    py[i],
                    0.1 * c0
                ),
                format!(
                    "state numerics.u_max: Some({}) or more (c0 follows), or lower the initial \
                     velocity",
                    round_up(s0)
                ),
            ));
        }

        {
            let init = |x: f64, y: f64| -> Result<(f64, f64, f64), CaseError> {
                let p0 = match &pressure {
                    P::Formula(f) => f.eval_checked(o, x, y)?,
                    P::Poisson { series, lo } => series.eval(x - lo.0, y - lo.1),
                };
                Ok((fu.eval_checked(o, x, y)?, fv.eval_checked(o, x, y)?, p0))
            };
            self.finish_open(
                &mut open,
                (&px, &py),
                &init,
                c0,
                u_max,
                u_in,
                rho0,
                gx.hypot(gy),
            )?;
        }
        let nm = &self.numerics;
        let mut cfg = FluidConfig::new(dx, rho0, c0);
        cfg.kernel = nm.kernel.kind();
        cfg.h = h;
        cfg.nu = self.physics.nu;
        cfg.delta = nm.delta;
        cfg.gravity.x = gx;
        cfg.gravity.y = gy;
        cfg.background_pressure = nm.background_pressure;
        cfg.cfl = nm.cfl;
        cfg.integrator = match nm.integrator {
            crate::IntegratorChoice::Rk4 => Integrator::Rk4,
        };
        cfg.periodic = Periodicity {
            x: self.domain.periodic_x,
            y: self.domain.periodic_y,
        };
        cfg.max_density_deviation = nm.max_density_deviation;
        cfg.density_gradient = match nm.density_gradient {
            crate::DensityGradientChoice::EveryStage => marea_fluid::DensityGradient::EveryStage,
            crate::DensityGradientChoice::StepStart => marea_fluid::DensityGradient::StepStart,
        };
        cfg.damping_zones = nm
            .damping_zones
            .iter()
            .map(|z| marea_fluid::DampingZone {
                start: z.start,
                end: z.end,
                strength: z.strength,
            })
            .collect();
        cfg.shifting = nm.shifting.map(|s| match s {
            crate::ShiftingChoice::Sun2017 => marea_fluid::Shifting::sun2017(nm.cfl, u_max / c0),
            crate::ShiftingChoice::Fickian => marea_fluid::Shifting::fickian(nm.cfl, u_max / c0),
        });
        if let Some(sh) = cfg.shifting.as_mut() {
            sh.carry_fields = nm.shifting_carries_fields;
        }
        cfg.viscous_term = match nm.viscous_term {
            crate::schema::ViscousTermChoice::MonaghanGingold => {
                marea_fluid::ViscousTerm::MonaghanGingold
            }
            crate::schema::ViscousTermChoice::CentralSmooth => {
                marea_fluid::ViscousTerm::CentralSmooth
            }
        };

        let limits = cfg.time_step_limits(u_max);
        let names = ["acoustic", "viscous", "body force"];
        let k = (0..3)
            .min_by(|&a, &b| limits[a].total_cmp(&limits[b]))
            .unwrap_or(0);
        let dt = limits[k];
        if self.end_time / dt > MAX_STEPS {
            let steps = format!("{:.1e} steps", self.end_time / dt);
            let (field, value, problem, fix) = match k {
                0 if self.numerics.c0.is_some() => (
                    "numerics.c0",
                    format!("Some({c0})"),
                    format!("the stated sound speed gives Δt = {dt:.3e} s: {steps} to end_time"),
                    "state a c0 of about 10 U_max (SPEC §1), or None to derive it".to_string(),
                ),
                0 if (p_max / rho0).sqrt() > u_max => (
                    "initial.pressure",
                    format!("max |p0| = {} Pa", short(p_max)),
                    format!(
                        "the initial pressure sets c0 = 10 √(max |p0|/ρ0) = {c0:.3e} m/s (SPEC \
                         §1), so Δt = {dt:.3e} s: {steps} to end_time"
                    ),
                    "check the pressure's units (Pa: water 10 m deep is at about 1e5 Pa), or \
                     state numerics.c0"
                        .to_string(),
                ),
                0 => (
                    "numerics.u_max",
                    format!("{u_max:e} m/s"),
                    format!(
                        "U_max sets c0 = 10 U_max = {c0:.3e} m/s, so Δt = {dt:.3e} s: {steps} \
                         to end_time"
                    ),
                    "check U_max (m/s), or state numerics.u_max".to_string(),
                ),
                1 => (
                    "physics.nu",
                    format!("{:e} m²/s", self.physics.nu),
                    format!("the viscous limit 0.125 h²/ν gives Δt = {dt:.3e} s: {steps}"),
                    "check ν (m²/s: water 1e-6) or coarsen the resolution".to_string(),
                ),
                _ => (
                    "physics.gravity",
                    format!("{:?}", self.physics.gravity),
                    format!("the body-force limit 0.25 √(h/|g|) gives Δt = {dt:.3e} s: {steps}"),
                    "check the gravity (m/s², e.g. (0.0, -9.81))".to_string(),
                ),
            };
            return Err(invalid(
                o,
                field,
                value,
                format!("{problem}, more than the {MAX_STEPS:.0e} marea accepts"),
                fix,
            ));
        }
        let streams = self.output_streams();
        let mut warnings = Vec::new();
        for &(field, interval) in &streams {
            if interval < dt {
                let steps = count_steps(self.end_time, dt, &streams);
                let unlimited = count_steps(self.end_time, dt, &[]);
                let problem = format!(
                    "the output interval {interval:e} s is shorter than the time step \
                     Δt = {dt:.3e} s ({} limit): every output time cuts a step, {steps} steps \
                     instead of {unlimited}",
                    names[k]
                );
                let fix = format!(
                    "give an interval ≥ Δt, e.g. Some({}), or None for no such output",
                    round_up(dt)
                );
                // Under Δt/2 the outputs more than double the run; refused. Between Δt/2 and
                // Δt the run is longer by less than that; it goes on, with a warning.
                if interval < 0.5 * dt {
                    return Err(invalid(&self.origin, field, short(interval), problem, fix));
                }
                warnings.push(format!("`{field}` = {}: {problem}; {fix}", short(interval)));
            }
        }
        // RK4's stable Courant number depends on the kernel (docs/LIMITS.md): on the peers'
        // dam break the Gaussian at h/Δx = 1.33 ran to CFL 3.2 (the cap of 3 is its), Wendland
        // C2 at h/Δx = 1.5 to 2.5 and blew up at 2.7 in the first 40 steps.
        if self.numerics.kernel == crate::schema::Kernel::WendlandC2 && self.numerics.cfl > 2.5 {
            warnings.push(format!(
                "`numerics.cfl` = {}: above 2.5, the largest Courant number at which RK4 with \
                 the Wendland C2 kernel stayed stable on the dam break (it blew up at 2.7; \
                 docs/LIMITS.md); use at most 2.5 with WendlandC2",
                self.numerics.cfl
            ));
        }
        let derived = Derived {
            dx,
            h,
            c0,
            u_max,
            dt,
            dt_limit: names[k],
            particles: n,
            steps_estimate: count_steps(self.end_time, dt, &streams),
            memory: estimate_for(n as f64),
            warnings,
        };
        Ok(Prepared {
            x: px,
            y: py,
            u,
            v,
            p,
            cfg,
            derived,
            solids,
            lattice_origin,
            probe_references,
            open,
        })
    }
}

impl Case {
    /// The output intervals that cut the step (the runner lands a step on each output time),
    /// with the field that sets each: series, frames, the probe/gauge/solid tables (when the
    /// case has any; `output.probes` or else `output.series`) and the energy rows
    /// (`output.energy.interval` or else `output.series`).
    pub(crate) fn output_streams(&self) -> Vec<(&'static str, f64)> {
        let o = &self.output;
        let mut v = Vec::new();
        if let Some(dt) = o.series {
            v.push(("output.series", dt));
        }
        if let Some(dt) = o.frames {
            v.push(("output.frames", dt));
        }
        let tables = !(self.probes.is_empty() && self.gauges.is_empty() && self.solids.is_empty());
        if tables {
            match (o.probes, o.series) {
                (Some(dt), _) => v.push(("output.probes", dt)),
                (None, Some(dt)) => v.push(("output.probes (inherits output.series)", dt)),
                (None, None) => {}
            }
        }
        if let Some(e) = &o.energy {
            match (e.interval, o.series) {
                (Some(dt), _) => v.push(("output.energy.interval", dt)),
                (None, Some(dt)) => v.push(("output.energy.interval (inherits output.series)", dt)),
                (None, None) => {}
            }
        }
        v
    }
}

impl Case {
    /// Refuses a run whose memory estimate exceeds `available` (B), naming the resolution
    /// that fits in 90 % of it (the particles scale as divisions²).
    pub(crate) fn check_memory(
        &self,
        est: &MemoryEstimate,
        available: f64,
    ) -> Result<(), CaseError> {
        if est.bytes <= available {
            return Ok(());
        }
        let d = self.resolution.divisions;
        // At most 90 % of what is available: room for the OS's buffers.
        let room = (0.9 * available - crate::memory::BASE_BYTES).max(0.0);
        let scale = (room / (est.bytes - crate::memory::BASE_BYTES)).sqrt();
        let fits = ((d as f64 * scale).floor() as u32).min(d.saturating_sub(1));
        let text = crate::memory::bytes_text;
        Err(invalid(
            &self.origin,
            "resolution.divisions",
            d,
            format!(
                "the run needs about {} ({:.3e} particles × {:.0} B, {:.0} ghosts × {:.0} B, \
                 neighbour lists included) and this machine has {} available",
                text(est.bytes),
                est.particles,
                est.per_particle,
                est.ghosts,
                est.per_ghost,
                text(available)
            ),
            if fits >= 1 {
                format!("lower resolution.divisions to {fits} or less (--set resolution={fits})")
            } else {
                "free memory or run on a larger machine".to_string()
            },
        ))
    }
}

/// A case whose time step would need more steps than this to reach its end time is refused:
/// at 1e6 particle-steps/s, 1e10 steps of a single particle take three hours, and such a
/// step comes from a value in the wrong units (a pressure of 1e300 Pa gives 2e148 steps).
const MAX_STEPS: f64 = 1e10;

/// Above this many output times the step count is estimated without listing them.
const LISTED_OUTPUTS: f64 = 2e6;

/// Number of steps from 0 to `end` (s) at the step `dt` (s) when every multiple of each
/// interval in `streams` is an output time the runner lands on. Within a gap G between two
/// such times the runner's rule ([`marea_fluid::Fluid::plan_step`]) takes steps of `dt` while
/// the rest is ≥ 1.5 dt, then the rest in one step (< dt) or two halves (< 1.5 dt). With more
/// than 2e6 output times, the count is ⌈end/dt⌉ plus one step per output time (an upper
/// bound).
pub(crate) fn count_steps(end: f64, dt: f64, streams: &[(&str, f64)]) -> u64 {
    // Counted in f64 (a non-physical case can ask for more than u64 holds; `as` saturates).
    let in_gap = |g: f64| -> f64 {
        let tol = 1e-9 * dt;
        if g <= tol {
            0.0
        } else if g < dt + tol {
            1.0
        } else {
            let k = if g >= 1.5 * dt {
                ((g - 1.5 * dt) / dt).floor() + 1.0
            } else {
                0.0
            };
            let r = g - k * dt;
            k + if r < dt + tol { 1.0 } else { 2.0 }
        }
    };
    let outputs: f64 = streams.iter().map(|&(_, d)| (end / d).floor()).sum();
    if outputs > LISTED_OUTPUTS || outputs.is_nan() {
        return ((end / dt).ceil() + outputs) as u64;
    }
    let mut next: Vec<f64> = vec![1.0; streams.len()];
    let mut t = 0.0;
    let mut steps = 0.0;
    loop {
        let mut tn = end;
        for (j, &(_, d)) in streams.iter().enumerate() {
            tn = tn.min(next[j] * d);
        }
        steps += in_gap(tn - t);
        t = tn;
        if t >= end * (1.0 - 1e-12) {
            return steps as u64;
        }
        for (j, &(_, d)) in streams.iter().enumerate() {
            while next[j] * d <= t * (1.0 + 1e-9) {
                next[j] += 1.0;
            }
        }
    }
}

impl Prepared {
    /// The scene: ρ_i = ρ0 + p_i/c0² (the state equation with the background pressure on top
    /// of the case's pressure), m_i = ρ_i Δx².
    pub(crate) fn into_scene(self, case: &Case) -> Result<Scene, CaseError> {
        let n = self.x.len();
        let vol = self.derived.dx * self.derived.dx;
        let pb = self.cfg.background_pressure;
        // Open sections: room for the particles they bring in without reallocating.
        let buffers: usize = self.open.iter().map(|s| s.particles.len()).sum();
        let mut parts = Particles::with_capacity(n + 2 * buffers);
        for i in 0..n {
            let rho = self.cfg.density(self.p[i] + pb);
            parts.push(self.x[i], self.y[i], self.u[i], self.v[i], rho, vol);
        }
        let mut fluid = Fluid::new(self.cfg, parts).map_err(|e| CaseError::Fluid {
            origin: case.origin.clone(),
            message: e.to_string(),
            fix: "report this: the case checks should have caught it".to_string(),
        })?;
        if let Some((lo, hi)) = case.domain.bounds {
            fluid.set_domain([lo.0, lo.1], [hi.0, hi.1]);
        }
        let mut bodies = Vec::new();
        // The space the fluid can reach, for the ghosts of the solids that do not move.
        let still = |s: &crate::solids::BuiltSolid| {
            s.body.is_none()
                && matches!(
                    s.motion,
                    marea_boundary::Motion::Fixed | marea_boundary::Motion::Sliding { .. }
                )
        };
        let reach = if self.solids.iter().any(still) {
            let obstacles: Vec<&marea_boundary::geometry::Solid> = self
                .solids
                .iter()
                .filter(|s| still(s))
                .map(|s| &s.solid)
                .collect();
            let mut seeds: Vec<[f64; 2]> = (0..n).map(|i| [self.x[i], self.y[i]]).collect();
            for sec in &self.open {
                seeds.extend(sec.particles.iter().map(|q| [q[0], q[1]]));
            }
            let support = self.derived.h * fluid.config().kernel.support_over_h();
            crate::reach::Reach::new(
                self.derived.dx,
                self.lattice_origin,
                case.domain.bounds,
                [case.domain.periodic_x, case.domain.periodic_y],
                &obstacles,
                &seeds,
                2.0 * support + 2.0 * self.derived.dx,
            )
        } else {
            None
        };
        let walls = if self.solids.is_empty() {
            None
        } else {
            let mut w = marea_boundary::Walls::new(fluid.config());
            w.set_contact(case.numerics.wall_contact);
            w.set_fit_min_det(case.numerics.mirror_fit_min_det);
            w.set_fit_bounded(case.numerics.mirror_fit_bounded);
            let origin = nalgebra::Point2::new(self.lattice_origin[0], self.lattice_origin[1]);
            for (k, s) in self.solids.into_iter().enumerate() {
                if let Some((body, start)) = s.body.clone() {
                    bodies.push(crate::SceneBody {
                        name: s.name.clone(),
                        solid: k,
                        body,
                        start,
                    });
                }
                let slip = match case.solids[k].condition {
                    crate::WallCondition::NoSlip => marea_boundary::SlipCondition::NoSlip,
                    crate::WallCondition::FreeSlip => marea_boundary::SlipCondition::FreeSlip,
                };
                let reachable = reach
                    .as_ref()
                    .filter(|_| still(&s))
                    .map(|r| move |q: &nalgebra::Point2<f64>| r.reachable(q));
                let b = w
                    .add_reaching(
                        &s.name,
                        s.solid,
                        slip,
                        s.motion,
                        s.reference,
                        origin,
                        reachable
                            .as_ref()
                            .map(|f| f as marea_boundary::ghosts::Reachable<'_>),
                    )
                    .map_err(|e| {
                        crate::error::invalid(
                            &case.origin,
                            format!("solids[{k}]"),
                            format!("{:?}", case.solids[k].name),
                            format!("its ghost particles cannot be generated: {e}"),
                            "check the shape's size against Δx",
                        )
                    })?;
                w.set_solid_divergence(b, case.solid_divergence(k));
            }
            Some(w)
        };
        let open = crate::open::build_open(fluid.config(), self.open, &case.origin)?;
        let d = &self.derived;
        let mut constants: BTreeMap<String, f64> = case.constants.clone();
        let (gx, gy) = case.physics.gravity;
        for (k, v) in [
            ("rho0", case.physics.rho0),
            ("nu", case.physics.nu),
            ("c0", d.c0),
            ("dx", d.dx),
            ("h", d.h),
            ("u_max", d.u_max),
            ("end_time", case.end_time),
            ("L", case.resolution.length),
            ("g", gx.hypot(gy)),
        ] {
            constants.entry(k.to_string()).or_insert(v);
        }
        Ok(Scene {
            case: case.clone(),
            name: case.name.clone(),
            fluid,
            end_time: case.end_time,
            output: Output {
                dir: case.output.dir.clone(),
                series: case.output.series,
                frames: case.output.frames,
                probes: case.output.probes.or(case.output.series),
                checkpoint: case.output.checkpoint,
                frame_format: case.output.frame_format,
                energy: case.output.energy.as_ref().map(|e| crate::EnergyOutput {
                    interval: e.interval.or(case.output.series).unwrap_or(f64::NAN),
                    mls: e.mls.then(|| {
                        (
                            e.mls_spacing.unwrap_or(self.derived.dx),
                            e.shepard_threshold,
                        )
                    }),
                }),
            },
            derived: self.derived,
            constants,
            walls,
            open,
            bodies,
            probes: case.probes.clone(),
            gauges: case.gauges.clone(),
            probe_references: self.probe_references,
        })
    }
}

impl Case {
    /// The ghost velocity of the continuity equation for solid `k` (index in `solids`):
    /// its own `ghost_divergence`, else `numerics.ghost_divergence`; `Auto` resolves by the
    /// solid's role (the wall velocity for a rigid body the liquid surrounds, SPEC §4's mirror
    /// for every other solid and for a body that holds the liquid; see
    /// `schema::GhostDivergence::Auto`).
    ///
    /// # Panics
    /// If there is no solid `k`.
    pub fn solid_divergence(&self, k: usize) -> marea_boundary::DivergenceMirror {
        use crate::schema::GhostDivergence;
        use marea_boundary::DivergenceMirror;
        let solid = &self.solids[k];
        let choice = match solid.ghost_divergence {
            Some(GhostDivergence::Auto) | None => self.numerics.ghost_divergence,
            Some(d) => d,
        };
        match choice {
            GhostDivergence::Mirror => DivergenceMirror::Mirror,
            GhostDivergence::Wall => DivergenceMirror::Wall,
            GhostDivergence::Auto if solid.body.is_some() && !solid.shape.holds_fluid() => {
                DivergenceMirror::Wall
            }
            GhostDivergence::Auto => DivergenceMirror::Mirror,
        }
    }
}
