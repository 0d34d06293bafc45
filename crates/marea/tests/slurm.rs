//! `marea sweep --slurm` against a real Slurm (issue 16, item 4): a one-node cluster
//! (controller and node on this machine, `scripts/slurm_single_node.sh`) runs the sweep's job
//! array, and `--collect` gathers the table. Needs Debian's `slurm-wlm` and `munge` and root;
//! `.ci/run` installs them and sets `MAREA_REQUIRE_SLURM=1`, under which a missing Slurm fails
//! the test instead of skipping it.

use std::path::{Path, PathBuf};
use std::process::Command;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Stops the cluster (state in `.0`) and removes the test's folder (`.1`) when the test
/// ends, passed or not.
struct Cluster(PathBuf, PathBuf);

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(workspace().join("scripts/slurm_single_node.sh"))
            .arg("stop")
            .arg(&self.0)
            .status();
        let _ = std::fs::remove_dir_all(&self.1);
    }
}

#[test]
fn a_slurm_job_array_runs_the_sweep() {
    let have = Command::new("sbatch").arg("--version").output().is_ok();
    if !have {
        assert!(
            std::env::var_os("MAREA_REQUIRE_SLURM").is_none(),
            "MAREA_REQUIRE_SLURM is set but sbatch is not installed (apt-get install slurm-wlm munge)"
        );
        eprintln!("skipped: no sbatch on this machine (set MAREA_REQUIRE_SLURM=1 to require it)");
        return;
    }
    let dir = std::env::temp_dir().join(format!("marea-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let state = dir.join("cluster");
    let up = Command::new(workspace().join("scripts/slurm_single_node.sh"))
        .arg("start")
        .arg(&state)
        .status()
        .unwrap();
    let _cluster = Cluster(state.clone(), dir.clone());
    assert!(
        up.success(),
        "the one-node Slurm did not start (see {})",
        state.display()
    );
    let conf = state.join("slurm.conf");
    let case = workspace()
        .join("cases/elliptic_patch.ron")
        .canonicalize()
        .unwrap();
    let file = dir.join("sweep.ron");
    std::fs::write(
        &file,
        format!(
            "Sweep(name: \"slurm_ep\", case: {case:?}, out: {:?},\n set: [(\"end_time\", \"0.002\"), (\"output.frames\", \"None\")],\n grid: [(\"resolution\", [\"8\", \"12\"]), (\"numerics.cfl\", [\"0.5\", \"1.0\"])],\n parallel: 2)\n",
            dir.join("out")
        ),
    )
    .unwrap();
    let marea = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_marea"))
            .arg("sweep")
            .arg(&file)
            .args(args)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    };
    marea(&["--slurm", "--cpus", "1"]);
    let o = Command::new("sbatch")
        .env("SLURM_CONF", &conf)
        .arg("--wait")
        .arg(dir.join("out/sweep.slurm"))
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "sbatch --wait: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    marea(&["--collect"]);
    let mut r = csv::Reader::from_path(dir.join("out/sweep.csv")).unwrap();
    let h: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let status = h.iter().position(|c| c == "status").unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 4);
    for row in &rows {
        assert_eq!(&row[status], "done", "{row:?}");
    }
    // Each array task left its log.
    let logs = std::fs::read_dir(dir.join("out"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with("slurm-")
        })
        .count();
    assert_eq!(logs, 4);
}
