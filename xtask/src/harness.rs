//! Runs the registered cases of a tier and writes `results.json`, `report.md` and the plots.

use crate::fit;
use crate::metric::{Entry, Metric, Results};
use crate::plot::{self, Chart, Style};
use crate::registry::{self, Plot, Run, Tier, ValidationCase};
use crate::report;
use anyhow::{Context, bail};
use std::path::{Path, PathBuf};

/// What `validate` was asked to do.
#[derive(Clone, Debug)]
pub struct Options {
    /// The tier.
    pub tier: Tier,
    /// Case ids to run (empty: all).
    pub only: Vec<String>,
    /// Output directory.
    pub out_dir: PathBuf,
}

/// Everything the report needs about one case.
#[derive(Clone, Debug)]
pub struct CaseReport {
    /// Case id.
    pub id: String,
    /// One-line description.
    pub title: String,
    /// Every run, failed ones included (with a failing `completed` metric).
    pub runs: Vec<Run>,
    /// Error messages of failed runs, by resolution.
    pub errors: Vec<(u32, String)>,
    /// Plots written for this case.
    pub plots: Vec<Plot>,
    /// Known failures of the case: `(metric, reason)`.
    pub known: Vec<(String, String)>,
}

/// The resolutions of a full tier, capped by the environment variable
/// `MAREA_VALIDATE_MAX_DIVISIONS` when it is set (e.g. `=50` runs the full tier without its
/// finest, hours-long resolution). The harness applies it to every case's full tier.
pub fn capped(list: Vec<u32>) -> Vec<u32> {
    match std::env::var("MAREA_VALIDATE_MAX_DIVISIONS")
        .ok()
        .and_then(|v| v.trim().parse::<u32>().ok())
    {
        Some(max) => list.into_iter().filter(|&n| n <= max).collect(),
        None => list,
    }
}

/// The error and its causes, `: `-separated, leaving out a cause whose text the previous
/// message already contains (errors that print their source themselves).
pub fn error_chain(e: &anyhow::Error) -> String {
    let mut out = String::new();
    let mut last = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if !last.contains(&text) {
            if !out.is_empty() {
                out.push_str(": ");
            }
            out.push_str(&text);
        }
        last = text;
    }
    out
}

/// The metric a failed run gets: `completed = 0`, failing.
pub fn failed_completion() -> Metric {
    Metric::completed(false)
}

/// Adds the observed order of convergence of each error metric of `case` to the finest run
/// (needs at least three successful resolutions) — reported, tolerance null.
pub fn add_convergence_orders(case: &dyn ValidationCase, runs: &mut [Run]) {
    let ok: Vec<usize> = (0..runs.len())
        .filter(|&i| runs[i].metric("completed") != Some(0.0) && runs[i].dx > 0.0)
        .collect();
    if ok.len() < 3 {
        return;
    }
    let finest = *ok
        .iter()
        .min_by(|&&a, &&b| runs[a].dx.total_cmp(&runs[b].dx))
        .expect("non-empty");
    for name in case.error_metrics() {
        let (mut dx, mut e) = (Vec::new(), Vec::new());
        for &i in &ok {
            if let Some(v) = runs[i].metric(name) {
                dx.push(runs[i].dx);
                e.push(v.abs());
            }
        }
        if dx.len() >= 3 {
            let p = fit::convergence_order(&dx, &e).unwrap_or(f64::NAN);
            runs[finest]
                .metrics
                .push(Metric::report(&format!("order_{name}"), p, None, ""));
        }
    }
}

/// The error-against-wall-time log-log plot of `case` (one series per error metric, each
/// point labelled with its resolution).
pub fn error_vs_cost_plot(
    case: &dyn ValidationCase,
    runs: &[Run],
    dir: &Path,
) -> anyhow::Result<Option<Plot>> {
    if runs.len() < 2 || case.error_metrics().is_empty() {
        return Ok(None);
    }
    let mut chart = Chart::new(
        &format!("{}: error against cost", case.id()),
        "wall time of the simulation (s)",
        "error",
    );
    chart.log_x = true;
    chart.log_y = true;
    for (k, name) in case.error_metrics().iter().enumerate() {
        let pts: Vec<(f64, f64)> = runs
            .iter()
            .filter_map(|r| r.metric(name).map(|v| (r.wall_s, v.abs())))
            .collect();
        for (r, p) in runs.iter().zip(&pts) {
            chart.notes.push((p.0, p.1, format!("  N={}", r.divisions)));
        }
        chart = chart.with(name, pts, plot::palette(k), Style::LinePoints);
    }
    let file = format!("{}_error_vs_cost.png", case.id());
    plot::draw(&dir.join(&file), &chart)?;
    Ok(Some(Plot {
        file,
        caption: format!(
            "{}: error against wall time, one point per resolution",
            case.id()
        ),
    }))
}

fn entry(id: &str, tier: Tier, r: &Run) -> Entry {
    Entry {
        id: id.to_string(),
        tier: tier.to_string(),
        resolution: r.divisions,
        particles: r.particles,
        steps: r.steps,
        wall_s: r.wall_s,
        particle_steps_per_s: r.throughput(),
        metrics: r.metrics.clone(),
    }
}

fn write_outputs(opts: &Options, reports: &[CaseReport]) -> anyhow::Result<()> {
    let results = Results {
        cases: reports
            .iter()
            .flat_map(|c| c.runs.iter().map(|r| entry(&c.id, opts.tier, r)))
            .collect(),
    };
    let json = serde_json::to_string_pretty(&results)?;
    std::fs::write(opts.out_dir.join("results.json"), json + "\n")
        .context("writing results.json")?;
    std::fs::write(
        opts.out_dir.join("report.md"),
        report::markdown(opts.tier, reports),
    )
    .context("writing report.md")?;
    Ok(())
}

fn run_line(case: &dyn ValidationCase, r: &Run) -> String {
    let id = case.id();
    let failed: Vec<&str> = r
        .metrics
        .iter()
        .filter(|m| !m.pass)
        .map(|m| m.name.as_str())
        .collect();
    let status = if failed.is_empty() {
        "ok".to_string()
    } else {
        format!("FAIL ({})", failed.join(", "))
    };
    let key: Vec<String> = r
        .metrics
        .iter()
        .filter(|m| m.tolerance.is_some() || case.error_metrics().contains(&m.name.as_str()))
        .map(|m| format!("{} = {:.4e}", m.name, m.value))
        .collect();
    format!(
        "{id:<16} N={:<4} {:>7} particles {:>7} steps {:>8.2} s {:>10.3e} p-steps/s  {}  {status}",
        r.divisions,
        r.particles,
        r.steps,
        r.wall_s,
        r.throughput(),
        key.join(", ")
    )
}

/// What a validation found: failing metrics as `(case, resolution, metric)`, split into
/// unexpected failures and the cases' documented known failures.
#[derive(Debug, Default)]
pub struct Outcome {
    /// Failures that make the validation fail.
    pub failures: Vec<(String, u32, Metric)>,
    /// Failures listed in the case's [`ValidationCase::known_failures`], with the reason.
    pub known: Vec<(String, u32, Metric, String)>,
    /// Known failures that passed this time: `(case, metric)`.
    pub unexpected_passes: Vec<(String, String)>,
    /// Gated metrics that passed.
    pub passed: usize,
}

/// Runs the cases, writes the outputs and returns what failed.
pub fn validate(opts: &Options) -> anyhow::Result<Outcome> {
    plot::register_fonts()?;
    let all = registry::all();
    for id in &opts.only {
        if !all.iter().any(|c| c.id() == id) {
            let known: Vec<&str> = all.iter().map(|c| c.id()).collect();
            bail!(
                "unknown case `{id}` in --only; known cases: {}",
                known.join(", ")
            );
        }
    }
    let cases: Vec<&dyn ValidationCase> = all
        .into_iter()
        .filter(|c| opts.only.is_empty() || opts.only.iter().any(|o| o == c.id()))
        .collect();
    std::fs::create_dir_all(&opts.out_dir)
        .with_context(|| format!("creating {}", opts.out_dir.display()))?;
    println!(
        "validate --tier {}: {} case(s) -> {}",
        opts.tier,
        cases.len(),
        opts.out_dir.display()
    );
    let mut reports: Vec<CaseReport> = Vec::new();
    for case in cases {
        let mut rep = CaseReport {
            id: case.id().to_string(),
            title: case.title().to_string(),
            runs: Vec::new(),
            errors: Vec::new(),
            plots: Vec::new(),
            known: case
                .known_failures()
                .iter()
                .map(|(m, r)| (m.to_string(), r.to_string()))
                .collect(),
        };
        // The one place the cap applies: cases list their full tier plainly.
        let resolutions = match opts.tier {
            Tier::Full => capped(case.resolutions(opts.tier)),
            Tier::Quick => case.resolutions(opts.tier),
        };
        for n in resolutions {
            match case.run(opts.tier, n) {
                Ok(run) => {
                    println!("{}", run_line(case, &run));
                    rep.runs.push(run);
                }
                Err(e) => {
                    let msg = error_chain(&e);
                    println!("{:<16} N={n:<4} FAILED: {msg}", case.id());
                    rep.errors.push((n, msg));
                    rep.runs.push(Run {
                        divisions: n,
                        metrics: vec![failed_completion()],
                        ..Default::default()
                    });
                }
            }
        }
        add_convergence_orders(case, &mut rep.runs);
        case.cross_resolution(opts.tier, &mut rep.runs);
        let ok: Vec<Run> = rep
            .runs
            .iter()
            .filter(|r| r.particles > 0)
            .cloned()
            .collect();
        if !ok.is_empty() {
            match case.plots(&ok, &opts.out_dir) {
                Ok(p) => rep.plots.extend(p),
                Err(e) => println!("{}: plots failed: {e:#}", case.id()),
            }
        }
        let done: Vec<Run> = ok
            .into_iter()
            .filter(|r| r.metric("completed") != Some(0.0))
            .collect();
        match error_vs_cost_plot(case, &done, &opts.out_dir) {
            Ok(Some(p)) => rep.plots.push(p),
            Ok(None) => {}
            Err(e) => println!("{}: error-vs-cost plot failed: {e:#}", case.id()),
        }
        for r in &rep.runs {
            for m in r
                .metrics
                .iter()
                .filter(|m| m.name.starts_with("order_") || m.name.starts_with("convergence_"))
            {
                println!(
                    "{:<16} N={:<4} {} = {:.3}",
                    case.id(),
                    r.divisions,
                    m.name,
                    m.value
                );
            }
        }
        reports.push(rep);
        write_outputs(opts, &reports)?;
    }
    Ok(classify(&reports))
}

/// Splits the failing metrics of `reports` into unexpected and known failures, and finds the
/// known failures that passed.
fn classify(reports: &[CaseReport]) -> Outcome {
    let mut out = Outcome::default();
    for c in reports {
        for r in &c.runs {
            for m in &r.metrics {
                let known = c.known.iter().find(|(k, _)| *k == m.name);
                if m.pass && m.tolerance.is_some() {
                    out.passed += 1;
                }
                match (m.pass, known) {
                    (false, Some((_, why))) => {
                        out.known
                            .push((c.id.clone(), r.divisions, m.clone(), why.clone()))
                    }
                    (false, None) => out.failures.push((c.id.clone(), r.divisions, m.clone())),
                    (true, Some((k, _))) if m.tolerance.is_some() => {
                        out.unexpected_passes.push((c.id.clone(), k.clone()))
                    }
                    _ => {}
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metric::Bound;
    use crate::registry::Tier;

    #[test]
    fn capped_filters_only_when_set() {
        // The variable is not set by the test runner.
        if std::env::var("MAREA_VALIDATE_MAX_DIVISIONS").is_err() {
            assert_eq!(capped(vec![25, 50, 100]), vec![25, 50, 100]);
        }
    }

    struct Fake;
    impl ValidationCase for Fake {
        fn id(&self) -> &'static str {
            "fake"
        }
        fn title(&self) -> &'static str {
            "fake"
        }
        fn resolutions(&self, _: Tier) -> Vec<u32> {
            vec![10, 20, 40]
        }
        fn run(&self, _: Tier, n: u32) -> anyhow::Result<Run> {
            let dx = 1.0 / n as f64;
            Ok(Run {
                divisions: n,
                dx,
                particles: (n * n) as usize,
                steps: 10,
                wall_s: 0.1,
                metrics: vec![Metric::report("err", 5.0 * dx * dx, None, "")],
                ..Default::default()
            })
        }
        fn error_metrics(&self) -> &'static [&'static str] {
            &["err"]
        }
        fn plots(&self, _: &[Run], _: &Path) -> anyhow::Result<Vec<Plot>> {
            Ok(vec![])
        }
    }

    #[test]
    fn error_chain_drops_repeated_causes() {
        #[derive(Debug)]
        struct Inner;
        impl std::fmt::Display for Inner {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("boom")
            }
        }
        impl std::error::Error for Inner {}
        #[derive(Debug)]
        struct Outer(Inner);
        impl std::fmt::Display for Outer {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "run failed: {}", self.0)
            }
        }
        impl std::error::Error for Outer {
            fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
                Some(&self.0)
            }
        }
        let e = anyhow::Error::new(Outer(Inner)).context("advancing");
        assert_eq!(error_chain(&e), "advancing: run failed: boom");
    }

    #[test]
    fn known_failures_are_reported_but_not_counted() {
        let run = Run {
            divisions: 10,
            metrics: vec![
                Metric::gated("a", 2.0, None, Some(1.0), Bound::Below, ""),
                Metric::gated("b", 2.0, None, Some(1.0), Bound::Below, ""),
                Metric::gated("c", 0.5, None, Some(1.0), Bound::Below, ""),
            ],
            ..Default::default()
        };
        let rep = CaseReport {
            id: "x".into(),
            title: "x".into(),
            runs: vec![run],
            errors: vec![],
            plots: vec![],
            known: vec![("b".into(), "why".into()), ("c".into(), "old".into())],
        };
        let o = classify(&[rep]);
        assert_eq!(o.failures.len(), 1);
        assert_eq!(o.failures[0].2.name, "a");
        assert_eq!(o.known.len(), 1);
        assert_eq!(
            (o.known[0].2.name.as_str(), o.known[0].3.as_str()),
            ("b", "why")
        );
        assert_eq!(
            o.unexpected_passes,
            vec![("x".to_string(), "c".to_string())]
        );
    }

    #[test]
    fn convergence_order_goes_to_the_finest_run() {
        let mut runs: Vec<Run> = Fake
            .resolutions(Tier::Quick)
            .into_iter()
            .map(|n| Fake.run(Tier::Quick, n).unwrap())
            .collect();
        add_convergence_orders(&Fake, &mut runs);
        assert!(runs[0].metric("order_err").is_none());
        assert!((runs[2].metric("order_err").unwrap() - 2.0).abs() < 1e-12);
        assert!((runs[2].throughput() - 160000.0).abs() < 1e-9);
        let e = entry("fake", Tier::Full, &runs[2]);
        assert_eq!(e.tier, "full");
        assert_eq!(e.resolution, 40);
        assert!(e.metrics.iter().all(|m| m.pass));
        assert!(!failed_completion().pass);
    }
}
