//! The `swarm-rmp` command as users call it: outputs, formats and bad input.

use std::path::Path;
use std::process::{Command, Output};

use swarm_rmp::scenario::{BUILTINS, SIZED};
use swarm_rmp::{Framework, Scenario};

fn swarm_rmp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swarm-rmp"))
        .args(args)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

#[test]
fn list_and_show_give_every_builtin() {
    let o = swarm_rmp(&["list"]);
    assert!(o.status.success());
    for (name, text) in BUILTINS {
        assert!(stdout(&o).lines().any(|l| l.starts_with(name)), "{name} missing from list");
        let shown = swarm_rmp(&["show", name]);
        assert!(shown.status.success());
        assert_eq!(stdout(&shown), *text, "show {name}");
    }
    for (name, description, _) in SIZED {
        // The library's description names no flag; the command renders its parameters as flags.
        assert!(!description.contains("--"), "{description}");
        let line = stdout(&o).lines().find(|l| l.starts_with(name)).map(str::to_owned);
        assert!(line.as_deref().is_some_and(|l| l.contains("(--robots N")), "{name}: {line:?}");
        let shown = swarm_rmp(&["show", name, "--robots", "5"]);
        assert!(shown.status.success() && stdout(&shown).matches("[[robot]]").count() == 5, "show {name}");
    }
    let o = swarm_rmp(&["show", "no-such"]);
    assert!(!o.status.success() && stderr(&o).contains("no built-in scenario `no-such`"), "{}", stderr(&o));
    assert!(stderr(&o).contains("random-goals"), "{}", stderr(&o));
}

#[test]
fn run_writes_trajectory_summary_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = swarm_rmp(&[
        "run",
        "goal-swap-rmpa",
        "--out",
        out.to_str().unwrap(),
        "--duration",
        "1",
        "--every",
        "10",
        "--framework",
        "decentralized",
        "--integrator",
        "euler",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,robot,x,y,vx,vy"));
    // 100 steps kept every 10th, plus the start: 11 states of 3 robots.
    assert_eq!(lines.count(), 11 * 3);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "scenario",
        "framework",
        "backend",
        "robots",
        "steps",
        "dt",
        "integrator",
        "min_pair_distance",
        "safety_distance",
        "collisions",
        "max_edge_error",
        "mean_edge_error",
        "final_edge_error",
        "final_goal_error",
        "jerk_integral",
        "lyapunov_max_increase",
        "limits_active",
        "wall_seconds",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks `{key}`");
    }
    assert_eq!(summary["framework"], "decentralized");
    assert_eq!(summary["integrator"], "euler");
    assert_eq!(summary["backend"], "cpu");
    assert_eq!(summary["steps"], 100);
    assert_eq!(summary["max_edge_error"], serde_json::Value::Null);
    let svg = std::fs::read_to_string(out.join("plot.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("goal-swap-rmpa"));
    let png = std::fs::read(out.join("plot.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "plot.png is not a PNG");
    // trajectory.npz is a zip of .npy arrays (python/tests/test_run.py reads it with numpy).
    assert!(std::fs::read(out.join("trajectory.npz")).unwrap().starts_with(b"PK\x03\x04"));
    assert_eq!(summary["every"], 10);
    // The printed summary is the written one.
    assert_eq!(serde_json::from_str::<serde_json::Value>(&stdout(&o)).unwrap()["steps"], 100);
}

#[test]
fn three_dimensional_runs_add_z_columns() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("three.toml");
    std::fs::write(
        &file,
        "framework = \"decentralized\"\ndim = 3\ndt = 0.01\nduration = 0.5\n\n[[robot]]\nposition = [0.0, 0.0, 0.0]\n\n[[robot]]\nposition = [1.0, 0.0, 0.5]\n\n\
         [[collision]]\npairs = \"all\"\nsafety_distance = 0.18\nalpha = 1e-5\nepsilon = 1e-8\neta = 0.2\n\n\
         [[goal]]\nkind = \"b\"\nrobot = 0\ntarget = [1.0, 0.0, 0.5]\nmetric = 1.0\nalpha = 1.0\neta = 2.0\n\n\
         [[goal]]\nkind = \"b\"\nrobot = 1\ntarget = [0.0, 0.0, 0.0]\nmetric = 1.0\nalpha = 1.0\neta = 2.0\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = swarm_rmp(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("t,robot,x,y,z,vx,vy,vz"));
    let a = swarm_rmp(&["accel", file.to_str().unwrap()]);
    assert_eq!(stdout(&a).lines().next(), Some("robot,ax,ay,az"));
}

#[test]
fn accel_prints_the_resolved_accelerations_to_full_precision() {
    for framework in [Framework::Centralized, Framework::Decentralized] {
        let s = Scenario::builtin("goal-swap-rmpa").unwrap();
        let expected = s.initial_acceleration(framework).unwrap();
        for backend in ["reference", "cpu"] {
            let o =
                swarm_rmp(&["accel", "goal-swap-rmpa", "--framework", &framework.to_string(), "--backend", backend]);
            assert!(o.status.success(), "{}", stderr(&o));
            let text = stdout(&o);
            let mut lines = text.lines();
            assert_eq!(lines.next(), Some("robot,ax,ay"));
            let printed: Vec<f64> = lines
                .flat_map(|l| l.split(',').skip(1).map(|v| v.parse::<f64>().unwrap()).collect::<Vec<_>>())
                .collect();
            assert!(text.lines().nth(1).unwrap().split(',').nth(1).unwrap().contains('e'));
            if backend == "reference" {
                // 17 significant digits round-trip an f64 exactly.
                assert_eq!(printed, expected.as_slice().to_vec());
            } else {
                // The fast CPU backend: the same formulas in another order, to rounding.
                let scale = 1.0 + expected.amax();
                assert!(
                    printed.iter().zip(expected.iter()).all(|(p, e)| (p - e).abs() <= 1e-12 * scale),
                    "{printed:?}"
                );
            }
        }
    }
}

/// A failed run into `out`, which did not exist, leaves no files and no folder behind.
fn assert_nothing_written(out: &Path) {
    for name in ["trajectory.csv", "summary.json", "plot.svg", "plot.png", "viewer.html"] {
        assert!(!out.join(name).exists(), "{name} was written by a failed run");
    }
    assert!(!out.exists(), "a failed run left its folder {}", out.display());
}

/// A run into `out` that failed after keeping states beyond its start: they are written, with
/// the failure (containing `cause`) in the summary; one that failed at its first step wrote
/// nothing. Either way `out` is then removed, so the next run starts from nothing.
fn assert_kept_up_to_failure(out: &Path, cause: &str, may_be_first_step: bool) {
    if may_be_first_step && !out.exists() {
        return;
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let failure = summary["failure"].as_str().unwrap_or_else(|| panic!("no failure in {summary}"));
    assert!(failure.contains(cause), "{failure}");
    assert!(out.join("viewer.html").exists() && out.join("trajectory.csv").exists());
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn bad_input_is_an_error_that_names_it_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out_arg = out.to_str().unwrap();

    let o = swarm_rmp(&["run", "no-such-scenario", "--out", out_arg]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no-such-scenario") && stderr(&o).contains("formation-rmpa"), "{}", stderr(&o));

    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "framework = \"centralized\"\ndim = 2\ndt = 0.01\nduration = 1.0\n\n[[robot]]\nposition = [0.0, 0.0]\n\n[[damper]]\nrobots = [3]\nmetric = 1.0\neta = 1.0\n").unwrap();
    let o = swarm_rmp(&["run", bad.to_str().unwrap(), "--out", out_arg]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("line 10") && stderr(&o).contains("robot index 3"), "{}", stderr(&o));
    assert_nothing_written(&out);

    // A robot whose only leaf is a distance leaf has a singular (rank-one) metric: the run
    // fails before writing anything.
    let singular = dir.path().join("singular.toml");
    std::fs::write(&singular, "framework = \"decentralized\"\ndim = 2\ndt = 0.01\nduration = 1.0\n\n[[robot]]\nposition = [0.0, 0.0]\n\n[[robot]]\nposition = [1.0, 0.0]\n\n[[damper]]\nrobots = [0]\nmetric = 1.0\neta = 1.0\n\n[[distance]]\nkind = \"a\"\nedges = [[0, 1]]\nmetric = 1.0\neta = 1.0\n").unwrap();
    let o = swarm_rmp(&["run", singular.to_str().unwrap(), "--out", out_arg]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("singular metric at robot 1"), "{}", stderr(&o));
    assert_nothing_written(&out);

    let o = swarm_rmp(&["run", "formation-rmpa", "--dt=-0.1", "--out", out_arg]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("dt"), "{}", stderr(&o));
    assert_nothing_written(&out);

    let o = swarm_rmp(&["run", "formation-rmpa", "--integrator", "leapfrog"]);
    assert!(!o.status.success() && stderr(&o).contains("leapfrog"));
}

#[test]
fn the_gpu_backend_runs_and_names_itself() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gpu");
    let o = swarm_rmp(&[
        "run",
        "goal-swap-rmpa",
        "--backend",
        "gpu",
        "--duration",
        "0.5",
        "--every",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["backend"], "gpu");
    assert_eq!(summary["framework"], "centralized");
    assert!(summary["cg_iterations_max"].as_u64().unwrap() > 0);
    assert_eq!(std::fs::read_to_string(out.join("trajectory.csv")).unwrap().lines().count(), 1 + 6 * 3);

    let o = swarm_rmp(&["accel", "two-teams", "--backend", "gpu"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).lines().count(), 1 + 9);

    let o = swarm_rmp(&["devices"]);
    assert!(o.status.success() && !stdout(&o).is_empty(), "{}", stderr(&o));
}

#[test]
fn gpu_backend_errors_name_the_cause() {
    let o = Command::new(env!("CARGO_BIN_EXE_swarm-rmp"))
        .args(["accel", "goal-swap-rmpa", "--backend", "gpu"])
        .env("WGPU_ADAPTER_NAME", "no-such-adapter")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("WGPU_ADAPTER_NAME") && err.contains("no-such-adapter") && err.contains("mesa-vulkan-drivers"),
        "{err}"
    );
}

#[test]
fn every_backend_runs_names_itself_and_reports_the_monitor_on_the_cpu() {
    let dir = tempfile::tempdir().unwrap();
    let summaries: Vec<serde_json::Value> = ["reference", "cpu"]
        .iter()
        .map(|backend| {
            let out = dir.path().join(backend);
            let args =
                ["run", "goal-swap-rmpa", "--backend", backend, "--duration", "2", "--out", out.to_str().unwrap()];
            let o = swarm_rmp(&args);
            assert!(o.status.success(), "{}", stderr(&o));
            let summary: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
            assert_eq!(summary["backend"], *backend);
            summary
        })
        .collect();
    // The fast backend's Lyapunov monitor against the reference's (SPEC §6), to 1e-6 relative.
    let v = |s: &serde_json::Value| s["lyapunov_initial"].as_f64().unwrap();
    assert!((v(&summaries[0]) - v(&summaries[1])).abs() <= 1e-6 * v(&summaries[0]));
    assert!(summaries[1]["lyapunov_max_increase"].is_number());
}

#[test]
fn threads_must_be_a_positive_number() {
    for bad in ["0", "two", "-1"] {
        let o = swarm_rmp(&["--threads", bad, "accel", "goal-swap-rmpa"]);
        assert!(!o.status.success(), "--threads {bad} was accepted");
        assert!(stderr(&o).contains("--threads"), "{}", stderr(&o));
    }
    let o = swarm_rmp(&["accel", "goal-swap-rmpa", "--threads", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn bench_reports_every_asked_backend_and_honours_rayon_num_threads() {
    let o = Command::new(env!("CARGO_BIN_EXE_swarm-rmp"))
        .args([
            "bench",
            "--workload",
            "peer",
            "--robots",
            "9",
            "--framework",
            "decentralized",
            "--backend",
            "reference,cpu",
        ])
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let line: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(line["threads"], 1);
    assert_eq!(line["workload"], "peer");
    for key in ["reference_step_seconds", "cpu_step_seconds", "cpu_bytes_per_robot", "cpu_monitor_share"] {
        assert!(line[key].as_f64().is_some_and(|v| v >= 0.0), "{key}: {line}");
    }
    assert!(line["gpu_step_seconds"].is_null() && line["gpu_cpu_ratio"].is_null(), "{line}");
}

#[test]
fn a_diverging_integration_is_an_error_on_every_backend_and_writes_nothing() {
    // goal-swap-rmpa at dt = 2 s blows up in one step (it used to run on silently, or hang in
    // the monitor): every backend stops, naming the step, the time, the robot and a smaller dt.
    let dir = tempfile::tempdir().unwrap();
    for backend in ["reference", "cpu", "gpu"] {
        let out = dir.path().join(backend);
        let o =
            swarm_rmp(&["run", "goal-swap-rmpa", "--dt", "2", "--backend", backend, "--out", out.to_str().unwrap()]);
        assert!(!o.status.success(), "{backend}");
        let e = stderr(&o);
        assert!(e.contains("diverged at step 1 (t = 2 s): robot 0") && e.contains("smaller --dt"), "{backend}: {e}");
        assert_nothing_written(&out);
    }
    // A bound of one's own: 1 mm stops the first step that moves a robot that far.
    let out = dir.path().join("bound");
    let o = swarm_rmp(&["run", "goal-swap-rmpa", "--divergence-bound", "1.0001", "--out", out.to_str().unwrap()]);
    assert!(!o.status.success() && stderr(&o).contains("bound 1.000e0 m"), "{}", stderr(&o));
    // That run fails at step 1766, after states were kept: they are written, to be watched,
    // with the failure in the summary (in the library's words), and the error is the command's.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let failure = summary["failure"].as_str().unwrap();
    assert!(failure.contains("diverged at step 1766") && failure.contains("smaller dt"), "{failure}");
    assert_eq!(summary["steps"], 1765);
    let rows = std::fs::read_to_string(out.join("trajectory.csv")).unwrap().lines().count();
    assert_eq!(rows, 1 + 3 * 1766, "a header and states 0 to 1765 of three robots");
    assert!(out.join("viewer.html").exists());
    assert!(stderr(&o).contains("failed, states kept up to its failure"), "{}", stderr(&o));
    let o = swarm_rmp(&["run", "goal-swap-rmpa", "--divergence-bound", "-1"]);
    assert!(!o.status.success() && stderr(&o).contains("divergence bound"), "{}", stderr(&o));
}

/// A decentralized team of `n` robots in a row `spacing` apart under collision avoidance
/// (`d_S` 0.18 m), each going 3 m up.
fn row_of_robots(n: usize, spacing: f64) -> String {
    let mut s =
        String::from("framework = \"decentralized\"\ndim = 2\ndt = 0.01\nduration = 2.0\nintegrator = \"rk4\"\n");
    for i in 0..n {
        s += &format!("\n[[robot]]\nposition = [{:?}, 0.0]\n", spacing * i as f64);
    }
    s += "\n[[collision]]\npairs = \"all\"\nsafety_distance = 0.18\nalpha = 1e-5\nepsilon = 1e-5\neta = 0.2\n";
    for i in 0..n {
        s += &format!(
            "\n[[goal]]\nkind = \"a\"\nrobot = {i}\ntarget = [{:?}, 3.0]\nw_u = 10.0\nw_l = 0.01\nsigma = 0.1\nbeta = 1.0\nalpha = 1.0\neta = 1.0\n",
            spacing * i as f64
        );
    }
    s
}

#[test]
fn robots_that_start_inside_or_near_their_safety_distance_are_named_on_every_backend() {
    let dir = tempfile::tempdir().unwrap();
    let file = |name: &str, text: String| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    // 20 robots 0.2 m apart (1.11 d_S): the end robots' barrier push (4.2e4 m/s² at rest)
    // blows the run up at any time step; the error names the start spacing, not the step.
    let row = file("row.toml", row_of_robots(20, 0.2));
    // Two robots 0.15 m apart: inside d_S, refused before anything runs.
    let mut inside = row_of_robots(2, 0.3);
    inside = inside.replacen("position = [0.3, 0.0]", "position = [0.15, 0.0]", 1);
    let inside = file("inside.toml", inside);
    // Two robots 0.21 m apart run, with a warning that names them.
    let near = file("near.toml", row_of_robots(2, 0.21));
    for backend in ["reference", "cpu", "gpu"] {
        let out = dir.path().join(format!("out-{backend}"));
        let run = |path: &str, dt: &str| {
            swarm_rmp(&["run", path, "--backend", backend, "--dt", dt, "--out", out.to_str().unwrap()])
        };
        for dt in ["0.01", "0.001"] {
            let o = run(&row, dt);
            let e = stderr(&o);
            // The GPU's float32 may find the metric singular before the state diverges.
            let failed = e.contains("diverged at step") || e.contains("singular metric");
            assert!(!o.status.success() && failed, "{backend} {dt}: {e}");
            assert!(e.contains("start 0.200 m apart, 1.11 times their safety distance 0.18 m"), "{backend}: {e}");
            assert!(e.contains("start them farther apart") && !e.contains("smaller --dt"), "{backend}: {e}");
            assert_kept_up_to_failure(&out, "start 0.200 m apart", true);
        }
        let o = run(&inside, "0.01");
        let e = stderr(&o);
        assert!(
            !o.status.success()
                && e.contains("robots 0 and 1 start 0.150 m apart, inside their safety distance 0.18 m"),
            "{backend}: {e}"
        );
        assert_nothing_written(&out);
        let o = run(&near, "0.01");
        let e = stderr(&o);
        assert!(o.status.success(), "{backend}: {e}");
        assert!(
            e.contains("warning: robots 0 and 1 start 0.210 m apart, 1.17 times their safety distance"),
            "{backend}: {e}"
        );
    }
}

#[test]
fn misspelled_keys_kinds_and_builtins_get_a_did_you_mean() {
    let dir = tempfile::tempdir().unwrap();
    let text = stdout(&swarm_rmp(&["show", "goal-swap-decentralized"]));
    for (from, to, expected) in [
        ("safety_distance", "safety_distanse", "did you mean `safety_distance`?"),
        ("kind = \"a\"", "kind = \"aa\"", "expected `a` or `b`; did you mean `a`?"),
        ("framework = \"decentralized\"", "framework = \"decentralised\"", "did you mean `decentralized`?"),
        ("[[goal]]", "[[goals]]", "did you mean `goal`?"),
    ] {
        let path = dir.path().join("typo.toml");
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        let o = swarm_rmp(&["run", path.to_str().unwrap(), "--out", dir.path().join("o").to_str().unwrap()]);
        assert!(!o.status.success() && stderr(&o).contains(expected), "{to}: {}", stderr(&o));
    }
    let o = swarm_rmp(&["show", "cirlce-swap"]);
    assert!(stderr(&o).contains("did you mean `circle-swap`?"), "{}", stderr(&o));
}

#[test]
fn newcomer_mistakes_get_errors_that_name_the_value_and_what_is_allowed() {
    let cases: [(&[&str], &str); 9] = [
        (&["run", "scenarios/nope.toml"], "scenarios/nope.toml: scenario file not found"),
        (&["run", "goal-swap-rmp"], "did you mean `goal-swap-rmpa`?"),
        (&["run", "goal-swap-rmpa", "--dt", "-0.01"], "dt: must be a positive number, got -0.01"),
        (&["run", "goal-swap-rmpa", "--every", "-1"], "'--every <EVERY>'"),
        (&["run", "goal-swap-rmpa", "--out", "/dev/null/x"], "/dev/null/x"),
        (&["run", "goal-swap-rmpa", "--duration", "0.001"], "shorter than one step of dt = 0.01 s"),
        (&["run", "goal-swap-rmpa", "--dt", "50"], "shorter than one step of dt = 50 s"),
        (&["run", "goal-swap-rmpa", "--duration", "0.015"], "not a whole number of steps of dt = 0.01 s"),
        (&["run", "potential-equivalence-baseline", "--framework", "decentralized"], "does not apply to it"),
    ];
    for (args, expected) in cases {
        let started = std::time::Instant::now();
        let o = swarm_rmp(args);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
        // Checked before anything runs (an unwritable --out no longer fails after the run).
        assert!(started.elapsed().as_secs_f64() < 10.0, "{args:?} took {:?}", started.elapsed());
    }
}

#[test]
fn gpu_environment_variables_are_checked_and_adapters_told_apart() {
    let with = |var: &str, value: &str, args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_swarm-rmp")).args(args).env(var, value).output().unwrap()
    };
    for args in [&["devices"][..], &["accel", "goal-swap-rmpa", "--backend", "gpu"]] {
        let o = with("WGPU_BACKEND", "foo", args);
        assert!(!o.status.success() && stderr(&o).contains("unknown backend `foo`"), "{args:?}: {}", stderr(&o));
    }
    let o = with("WGPU_ADAPTER_NAME", "nonexistent", &["accel", "goal-swap-rmpa", "--backend", "gpu"]);
    assert!(!o.status.success() && stderr(&o).contains("(Vulkan)"), "{}", stderr(&o));
    let o = with("WGPU_ADAPTER_NAME", "nonexistent", &["devices"]);
    assert!(!o.status.success() && stderr(&o).contains("matches no adapter"), "{}", stderr(&o));
}

#[test]
fn bench_rejects_swarms_it_cannot_build_as_asked() {
    for (args, expected) in [
        (&["bench", "--robots", "0"][..], "at least 2 robots, got 0"),
        (&["bench", "--robots", "100", "--pairs-per-robot", "3"], "must be even"),
        (&["bench", "--workload", "peer", "--robots", "100", "--pairs-per-robot", "6"], "use one of [4, 8, 12, 20"),
    ] {
        let o = swarm_rmp(args);
        assert!(!o.status.success() && stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_run_says_its_outcome_and_names_a_jam_but_not_a_short_run() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        let out = dir.path().join("run");
        let mut all = vec!["run"];
        all.extend(args);
        all.extend(["--every", "100", "--out", out.to_str().unwrap()]);
        let o = swarm_rmp(&all);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        stderr(&o)
    };
    // RVO2's Circle at 60 robots jams with the paper's leaves: said plainly, and named.
    let jam = run(&["circle-swap", "--robots", "60", "--duration", "40", "--paper-leaves"]);
    assert!(jam.contains("0 of 60 robots home (0.0 %), no collision, closest approach 0.2"), "{jam}");
    assert!(jam.contains("40 s simulated") && jam.contains("(d_S 0.18 m)"), "{jam}");
    assert!(jam.contains("warning: jammed: 60 of 60 robots with goals are not home at the end"), "{jam}");
    // The crowd leaves (the default) bring the same crowd home, outside d_S.
    let crowd = run(&["circle-swap", "--robots", "60", "--duration", "40"]);
    assert!(crowd.contains("60 of 60 robots home (100.0 %), all by ") && crowd.contains("no collision"), "{crowd}");
    // The goal swap gets home: its time said, no warning.
    let home = run(&["goal-swap-decentralized"]);
    assert!(home.contains("3 of 3 robots home (100.0 %), all by ") && !home.contains("warning"), "{home}");
    // Cycling goals are counted by the points reached.
    let cycles = run(&["two-teams"]);
    assert!(cycles.contains("goal points reached by 2 cycling robots"), "{cycles}");
    // A run stopped after 2 s is short, not over-damped or jammed.
    let short = run(&["random-goals", "--duration", "2"]);
    assert!(!short.contains("warning"), "{short}");
    // A duration the step does not divide is suggested to the step's digits.
    let o =
        swarm_rmp(&["run", "goal-swap-decentralized", "--dt", "0.03", "--out", dir.path().join("x").to_str().unwrap()]);
    assert!(stderr(&o).contains("use --duration 20.01 or"), "{}", stderr(&o));
}

#[test]
fn a_run_that_does_not_move_says_so() {
    // two-teams on the RMP-forest freezes (its stiff, strongly damped edges damp each robot's
    // own velocity): the run warns on stderr and in summary.json; a run that moves does not.
    let dir = tempfile::tempdir().unwrap();
    for (name, framework, frozen) in [("two-teams", "decentralized", true), ("formation-rmpa", "centralized", false)] {
        let out = dir.path().join(name);
        let args = [
            "run",
            name,
            "--framework",
            framework,
            "--duration",
            "10",
            "--every",
            "100",
            "--out",
            out.to_str().unwrap(),
        ];
        let o = swarm_rmp(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(stderr(&o).contains("warning: the team barely moved"), frozen, "{name}: {}", stderr(&o));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(summary["warnings"].as_array().unwrap().is_empty(), !frozen, "{name}");
    }
}

/// One rule for ill-conditioned centralized solves on every backend (SPEC §4.2): cyclic
/// pursuit run centralized holds the triangle's rotation only by far-apart collision leaves,
/// and its root metric becomes nearly singular at t ≈ 15.4 s. The CPU pipeline's and the GPU's
/// refined solves cannot be trusted from step 1,541; the reference's direct solve either
/// rejects the metric as singular or, where the last pivot is just above its threshold, takes
/// an answer so large that the integration diverges a step later (which of the two depends on
/// the last bits of the leaves). Each fails within a few steps of 1,541, says when, and writes
/// the states it kept before the failure.
#[test]
fn an_ill_conditioned_centralized_run_fails_on_every_backend_and_says_when() {
    for (backend, expected) in [
        ("reference", &["singular metric", "diverged"][..]),
        ("cpu", &["ill-conditioned"][..]),
        ("gpu", &["ill-conditioned"][..]),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let o = swarm_rmp(&[
            "run",
            "cyclic-pursuit",
            "--framework",
            "centralized",
            "--duration",
            "20",
            "--backend",
            backend,
            "--out",
            out.to_str().unwrap(),
        ]);
        let e = stderr(&o);
        assert!(!o.status.success(), "{backend}: {e}");
        assert!(expected.iter().any(|x| e.contains(x)) && e.contains("(t = "), "{backend}: {e}");
        let step: u32 = e
            .split("step ")
            .nth(1)
            .and_then(|rest| rest.split(|c: char| !c.is_ascii_digit()).next())
            .and_then(|digits| digits.parse().ok())
            .unwrap_or_else(|| panic!("{backend}: no step in {e}"));
        assert!((1_536..=1_546).contains(&step), "{backend}: step {step}: {e}");
        if backend != "reference" {
            assert!(e.contains("robot ") && e.contains("--backend"), "{backend}: {e}");
        }
        // The states before the failure are kept, to be watched.
        assert_kept_up_to_failure(&out, "(t = ", false);
    }
}

/// A centralized batched run reports the quality of its solves (SPEC §4.2): the most rounds,
/// the largest condition estimate and the largest error bound, which is at least `κ̂ · ε` and
/// within the accepted 0.1; the reference (a direct solve) reports none.
#[test]
fn centralized_runs_report_their_solves_condition_and_error_bound() {
    for (backend, precision) in [("cpu", None), ("gpu", None), ("gpu", Some("f32")), ("reference", None)] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let mut args =
            vec!["run", "formation-rmpa", "--duration", "1", "--backend", backend, "--out", out.to_str().unwrap()];
        args.extend(precision.iter().flat_map(|p| ["--precision", *p]));
        let o = swarm_rmp(&args);
        let case = format!("{backend} {precision:?}");
        assert!(o.status.success(), "{case}: {}", stderr(&o));
        let s: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        let (rounds, condition, bound) = (&s["cg_iterations_max"], &s["cg_condition_max"], &s["cg_error_bound_max"]);
        if backend == "reference" {
            assert!(
                rounds.is_null() && condition.is_null() && bound.is_null() && s["cg_residual_max"].is_null(),
                "{s}"
            );
            continue;
        }
        // The device says what ran: float64 (the CPU; the GPU's default for centralized runs
        // where the adapter has it, as lavapipe does), an f32 solve refined in float64, or an
        // f32 solve alone. Float64 residuals meet 1e-12 (the refinement's target, and the
        // float64 CG's 1e-13); an f32 solve alone, its 1e-5.
        let device = s["device"].as_str().unwrap();
        let f32_evaluation = device.contains("float32");
        assert_eq!(f32_evaluation, precision == Some("f32"), "{case}: {device}");
        let float64_residual = !f32_evaluation || device.contains("float64 refinement");
        let residual = s["cg_residual_max"].as_f64().unwrap();
        assert!(residual > 0.0 && residual <= if float64_residual { 1e-12 } else { 1e-5 }, "{case}: {s}");
        assert_eq!(s["overrides"]["precision"].as_str(), precision, "{case}");
        let epsilon = if f32_evaluation { f32::EPSILON as f64 } else { f64::EPSILON };
        let (condition, bound) = (condition.as_f64().unwrap(), bound.as_f64().unwrap());
        // formation-rmpa is one formation, whose block preconditions it exactly: a round or
        // two, and κ̂ = 1 (up to rounding).
        assert!(rounds.as_u64().unwrap() >= 1 && condition >= 1.0 - 1e-6, "{case}: {s}");
        assert!(bound >= condition * epsilon * (1.0 - 1e-6) && bound <= 0.1, "{case}: {s}");
    }
}

/// `accel` on a batched backend says how its centralized solve went (on stderr, so the CSV
/// stays clean): rounds, condition estimate and error bound; the reference says nothing.
#[test]
fn accel_reports_the_centralized_solve() {
    for backend in ["cpu", "gpu", "reference"] {
        let o = swarm_rmp(&["accel", "formation-rmpa", "--backend", backend]);
        assert!(o.status.success(), "{backend}: {}", stderr(&o));
        let said = stderr(&o);
        assert_eq!(
            said.contains("centralized solve: ") && said.contains("error bound"),
            backend != "reference",
            "{backend}: {said}"
        );
        assert!(stdout(&o).lines().all(|l| !l.contains("solve")), "{backend}: the CSV is clean");
    }
}

#[test]
fn sized_builtins_run_at_any_size_and_report_goals_and_neighbours() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = swarm_rmp(&[
        "run",
        "random-goals",
        "--robots",
        "40",
        "--seed",
        "5",
        "--duration",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["robots"], 40);
    assert_eq!(summary["cutoff"], 0.5);
    assert_eq!(summary["overrides"]["paper_leaves"], false);
    assert_eq!(summary["overrides"]["robots"], 40);
    assert_eq!(summary["overrides"]["seed"], 5);
    let reached = summary["goals_reached"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&reached), "{summary}");
    assert!(summary["time_to_goals"].is_null(), "not all 40 reach their goals in 1 s: {summary}");
    let (most, mean) = (summary["neighbours_max"].as_u64().unwrap(), summary["neighbours_mean"].as_f64().unwrap());
    assert!(most >= 1 && mean > 0.5 && mean <= most as f64, "{summary}");
    // `show` writes the generated file, which runs as the built-in does.
    let file = dir.path().join("swarm.toml");
    let o = swarm_rmp(&["show", "random-goals", "--robots", "40", "--seed", "5"]);
    std::fs::write(&file, o.stdout).unwrap();
    let from_file = dir.path().join("from-file");
    let o = swarm_rmp(&["run", file.to_str().unwrap(), "--duration", "1", "--out", from_file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let same = |path: &Path| std::fs::read_to_string(path.join("trajectory.csv")).unwrap();
    assert_eq!(same(&out), same(&from_file));
    // A size where none applies names the flag and the built-in.
    let o = swarm_rmp(&["run", "two-teams", "--robots", "10"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--robots") && stderr(&o).contains("two-teams"), "{}", stderr(&o));
    // And the paper scenarios have goals the summary can say were reached.
    let gs = dir.path().join("gs");
    swarm_rmp(&["run", "goal-swap-rmpa", "--out", gs.to_str().unwrap()]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(gs.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["goals_reached"], 1.0, "{summary}");
    let t = summary["time_to_goals"].as_f64().unwrap();
    assert!(t > 1.0 && t < 20.0, "{summary}");
    assert!(summary["cutoff"].is_null());
    // A swarm's trajectory is thinned to about 200,000 robot-states unless --every says
    // otherwise: 2,000 robots over 200 steps (of 0.005 s) keep every 2nd state, 101 of them.
    let swarm = dir.path().join("swarm");
    let o =
        swarm_rmp(&["run", "random-goals", "--robots", "2000", "--duration", "1", "--out", swarm.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(swarm.join("summary.json")).unwrap()).unwrap();
    assert_eq!((summary["every"].as_u64(), summary["overrides"]["every"].is_null()), (Some(2), true));
    let rows = std::fs::read_to_string(swarm.join("trajectory.csv")).unwrap().lines().count() - 1;
    assert_eq!(rows, 101 * 2000);
}

#[test]
fn montecarlo_writes_its_results_and_its_shards_merge_into_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let at = |name: &str| dir.path().join(name).display().to_string();
    let study = |out: &str, extra: &[&str]| {
        let rollouts = if extra.contains(&"--rollouts") { &[][..] } else { &["--rollouts", "6"][..] };
        let mut args = vec!["montecarlo", "goal-swap-decentralized", "--seed", "3"];
        args.extend(rollouts);
        args.extend(["--duration", "1", "--quiet", "--out", out]);
        args.extend(extra);
        swarm_rmp(&args)
    };
    let whole = study(&at("whole"), &[]);
    assert!(whole.status.success(), "{}", stderr(&whole));
    let summary: serde_json::Value = serde_json::from_str(stdout(&whole).trim()).unwrap();
    for key in [
        "scenario",
        "backend",
        "rollouts",
        "seed",
        "batch",
        "collision_probability",
        "collision_ci95",
        "success_probability",
        "success_ci95",
        "min_pair_distance_quantiles",
        "final_goal_error_quantiles",
        "time_to_goals_mean",
        "time_to_goals_ci95",
        "rollouts_per_second",
        "robot_steps_per_second",
        "wall_seconds",
        "complete",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks `{key}`: {summary}");
    }
    assert_eq!((summary["rollouts"].as_u64(), summary["complete"].as_bool()), (Some(6), Some(true)));
    let csv = std::fs::read_to_string(dir.path().join("whole/rollouts.csv")).unwrap();
    assert!(csv.starts_with("index,collision[0].eta,min_pair_distance,") && csv.lines().count() == 7, "{csv}");
    assert!(std::fs::read_to_string(dir.path().join("whole/histograms.svg")).unwrap().contains("closest approach"));
    for k in 0..2 {
        let shard = study(&at(&format!("shard{k}")), &["--shard", &format!("{k}/2"), "--batch", "2"]);
        assert!(shard.status.success(), "{}", stderr(&shard));
    }
    // The worst rollouts kept, each with its viewer, linked from study.html; one replayed alone.
    let kept = study(&at("kept"), &["--keep", "2"]);
    assert!(kept.status.success(), "{}", stderr(&kept));
    assert_eq!(std::fs::read_to_string(dir.path().join("kept/rollouts.csv")).unwrap(), csv);
    let page = std::fs::read_to_string(dir.path().join("kept/study.html")).unwrap();
    let links: Vec<&str> = page.split("href=\"").skip(1).filter_map(|s| s.split('"').next()).collect();
    assert_eq!(links.iter().filter(|l| l.ends_with("/viewer.html")).count(), 2, "{page}");
    for link in &links {
        assert!(dir.path().join("kept").join(link).is_file(), "study.html links a missing {link}");
    }
    assert!(page.contains("<svg") && page.contains("closest approach"), "the histograms are inline");
    let worst = links[0].trim_end_matches("/viewer.html").trim_start_matches("rollout-");
    let replay = study(&at("replay"), &["--replay", worst]);
    assert!(replay.status.success(), "{}", stderr(&replay));
    let replayed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("replay/summary.json")).unwrap()).unwrap();
    let kept_run: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join(format!("kept/rollout-{worst}/summary.json"))).unwrap(),
    )
    .unwrap();
    assert_eq!(replayed["min_pair_distance"], kept_run["min_pair_distance"]);
    assert!(dir.path().join("replay/viewer.html").is_file());
    let merged = swarm_rmp(&["merge", &at("shard1"), &at("shard0"), "--out", &at("merged")]);
    assert!(merged.status.success(), "{}", stderr(&merged));
    assert_eq!(std::fs::read_to_string(dir.path().join("merged/rollouts.csv")).unwrap(), csv);
    // Half the shards merge into half a study, which says so.
    let half = swarm_rmp(&["merge", &at("shard0"), "--out", &at("half")]);
    assert!(half.status.success(), "{}", stderr(&half));
    assert!(
        stderr(&half)
            .contains("warning: the results hold 3 of the study's 6 rollouts (ranges [[0, 3]]): \"complete\": false"),
        "{}",
        stderr(&half)
    );
    // Bad requests are named.
    for (extra, words) in [
        (&["--shard", "2/2"][..], "0 <= K < N"),
        (&["--backend", "reference"][..], "batched"),
        (&["--rollouts", "0"][..], "--rollouts"),
        (&["--replay", "6"][..], "6 is not one of the study's 6 rollouts"),
        (&["--replay", "1", "--keep", "2"][..], "cannot be used with"),
        (&["--layout-seed", "2"][..], "--layout-seed applies to: circle-swap, random-goals"),
    ] {
        let o = study(&at("bad"), extra);
        assert!(!o.status.success() && stderr(&o).contains(words), "{extra:?}: {}", stderr(&o));
    }
}

#[test]
fn a_study_without_randomization_is_refused_and_its_sigmas_can_come_from_flags() {
    let dir = tempfile::tempdir().unwrap();
    let at = |name: &str| dir.path().join(name).display().to_string();
    let study = |out: &str, extra: &[&str]| {
        let mut args = vec!["montecarlo", "circle-swap", "--robots", "12", "--rollouts", "4", "--duration", "0.5"];
        args.extend(["--quiet", "--out", out]);
        args.extend(extra);
        swarm_rmp(&args)
    };
    // circle-swap has no [montecarlo] table: every rollout would be the same run.
    let o = study(&at("plain"), &[]);
    let e = stderr(&o);
    assert!(!o.status.success() && e.contains("`circle-swap` has no randomization"), "{e}");
    assert!(e.contains("give the study --position-sigma, --velocity-sigma, --goal-sigma or --sensing-sigma"), "{e}");
    assert!(e.contains("[montecarlo]\nposition_sigma = 0.01"), "the template: {e}");
    assert!(!dir.path().join("plain").exists());
    // A sigma from the command line: rollouts differ, and the summary says what ran.
    let noisy = study(&at("noisy"), &["--position-sigma", "0.01", "--goal-sigma", "0.02"]);
    assert!(noisy.status.success(), "{}", stderr(&noisy));
    let summary: serde_json::Value = serde_json::from_str(stdout(&noisy).trim()).unwrap();
    assert_eq!(summary["sigmas"], serde_json::json!({"position": 0.01, "velocity": 0.0, "goal": 0.02, "sensing": 0.0}));
    let q = summary["min_pair_distance_quantiles"].as_array().unwrap().clone();
    assert_ne!(q[0], q[2], "the rollouts differ: {summary}");
    // Shards of studies with different noise are different studies.
    let k0 = study(&at("k0"), &["--position-sigma", "0.01", "--shard", "0/2"]);
    let k1 = study(&at("k1"), &["--position-sigma", "0.02", "--shard", "1/2"]);
    assert!(k0.status.success() && k1.status.success(), "{}{}", stderr(&k0), stderr(&k1));
    let merged = swarm_rmp(&["merge", &at("k0"), &at("k1"), "--out", &at("merged")]);
    assert!(!merged.status.success(), "shards of different noise merged");
    // Bad sigmas are named by their flag.
    for (extra, words) in [
        (&["--goal-sigma=-1"][..], "invalid --goal-sigma: must be a number of at least 0, got -1"),
        (&["--sensing-sigma", "0.01"][..], "invalid --sensing-sigma: sensing noise with a collision on all pairs"),
    ] {
        let o = study(&at("bad"), extra);
        assert!(!o.status.success() && stderr(&o).contains(words), "{extra:?}: {}", stderr(&o));
    }
}

/// The viewer's data object in a page.
fn viewer_data(page: &str) -> serde_json::Value {
    let body = &page[page.find(r#"<script id="data" type="application/json">"#).expect("the data")..];
    let body = &body[body.find('>').unwrap() + 1..body.find("</script>").unwrap()];
    serde_json::from_str(&body.replace("<\\/", "</")).unwrap()
}

#[test]
fn view_writes_the_viewer_of_every_builtins_run_directory() {
    let dir = tempfile::tempdir().unwrap();
    let sized: Vec<&str> = SIZED.iter().map(|s| s.0).collect();
    for name in BUILTINS.iter().map(|b| b.0).chain(sized) {
        let out = dir.path().join(name);
        let out_arg = out.to_str().unwrap();
        // Half a second, in whole steps (the Robotarium's are 0.033 s).
        let duration = if name == "robotarium-formation" { "0.495" } else { "0.5" };
        let mut run = vec!["run", name, "--duration", duration, "--out", out_arg];
        if SIZED.iter().any(|s| s.0 == name) {
            run.extend(["--robots", "12"]);
        }
        let o = swarm_rmp(&run);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains("viewer.html"), "{name}: {}", stderr(&o));
        let written = std::fs::read_to_string(out.join("viewer.html")).unwrap();
        std::fs::remove_file(out.join("viewer.html")).unwrap();
        let o = swarm_rmp(&["view", out_arg]);
        assert!(o.status.success(), "view {name}: {}", stderr(&o));
        let viewed = std::fs::read_to_string(out.join("viewer.html")).unwrap();
        let (a, b) = (viewer_data(&written), viewer_data(&viewed));
        for key in ["title", "dim", "robots", "teams", "goals", "safety_distance", "figures", "headed", "headings"] {
            assert_eq!(a[key], b[key], "{name}: `{key}` differs between the run's viewer and view's");
        }
        // The unicycles' headings are drawn: every robot's, at every frame, from facing +x.
        if name == "robotarium-formation" {
            assert_eq!(a["headed"], serde_json::json!([0, 1, 2, 3, 4]), "{name}");
            let headings = a["headings"].as_array().unwrap();
            assert_eq!(headings.len(), a["times"].as_array().unwrap().len(), "{name}");
            assert_eq!(headings[0], serde_json::json!([0.0, 0.0, 0.0, 0.0, 0.0]), "{name}");
        } else {
            assert!(a["headings"].is_null(), "{name}: headings without a robot that has one");
        }
        let last = |d: &serde_json::Value| d["times"].as_array().unwrap().last().unwrap().as_f64().unwrap();
        let end: f64 = duration.parse().unwrap();
        assert!((last(&a) - end).abs() < 1e-9 && (last(&b) - end).abs() < 1e-9, "{name}: the viewers end early");
    }
}

#[test]
fn view_of_a_scenario_file_needs_the_file_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("mine.toml");
    std::fs::write(&file, BUILTINS.iter().find(|b| b.0 == "goal-swap-rmpa").unwrap().1).unwrap();
    let out = dir.path().join("out");
    let o = swarm_rmp(&["run", file.to_str().unwrap(), "--duration", "0.2", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = swarm_rmp(&["view", out.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("`mine`, which is no built-in") && stderr(&o).contains("--scenario"), "{}", stderr(&o));
    let o = swarm_rmp(&["view", out.to_str().unwrap(), "--scenario", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    // A trajectory cut short is named with its line.
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let cut: Vec<&str> = csv.lines().collect();
    std::fs::write(out.join("trajectory.csv"), cut[..cut.len() - 1].join("\n")).unwrap();
    let o = swarm_rmp(&["view", out.to_str().unwrap(), "--scenario", file.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("trajectory.csv") && stderr(&o).contains("the last state stops at robot 1 of 3"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn run_writes_the_snapshots_figure_when_asked_and_refuses_a_bad_count() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("snap");
    let o = swarm_rmp(&["run", "formation-rmpa", "--snapshots", "4", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(out.join("snapshots.svg")).unwrap();
    assert_eq!(svg.matches(">t = ").count(), 4, "{svg}");
    assert!(std::fs::read(out.join("snapshots.png")).unwrap().starts_with(b"\x89PNG"));
    let bad = dir.path().join("bad");
    let o = swarm_rmp(&["run", "formation-rmpa", "--snapshots", "1", "--out", bad.to_str().unwrap()]);
    let e = stderr(&o);
    assert!(!o.status.success() && e.contains("--snapshots") && e.contains("2 to 12"), "{e}");
    assert_nothing_written(&bad);
}
