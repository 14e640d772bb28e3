//! Batched Monte Carlo rollouts (`swarm_rmp::montecarlo`): a rollout is a function of the
//! scenario, the seed and its index, whatever the batch, the shard or the run; the statistics
//! are those of the rows; the CPU and the GPU agree within the equivalence tests' tolerance;
//! failures are counted and the batch goes on; a bad `[montecarlo]` table is named.

use std::sync::atomic::{AtomicBool, Ordering};

use swarm_rmp::montecarlo::{Results, Study};
use swarm_rmp::scenario::RunOptions;
use swarm_rmp::sim::Backend;
use swarm_rmp::stats::{wilson, Z95};
use swarm_rmp::Scenario;

/// The paper's three-robot goal swap with every kind of randomization (`[montecarlo]` of the
/// built-in: initial state, goals, sensing noise and a varied collision damping), over
/// `duration` seconds.
fn goal_swap() -> Scenario {
    Scenario::builtin("goal-swap-decentralized").unwrap()
}

fn study(scenario: &Scenario, rollouts: u32, backend: Backend, duration: f64, batch: Option<usize>) -> Study<'_> {
    Study {
        scenario,
        seed: 7,
        rollouts,
        shard: (0, 1),
        options: RunOptions { backend, duration: Some(duration), ..Default::default() },
        batch,
    }
}

fn run(study: &Study) -> Results {
    study.run(|_| (), &AtomicBool::new(false)).unwrap()
}

fn csv(results: &Results) -> String {
    String::from_utf8(results.files().unwrap()[0].1.clone()).unwrap()
}

#[test]
fn a_rollout_is_the_same_whatever_the_batch_and_when_repeated() {
    let s = goal_swap();
    let whole = run(&study(&s, 12, Backend::Cpu, 3.0, None));
    assert_eq!(whole.rows.len(), 12);
    assert!(whole.summary.complete && whole.summary.batch == 12);
    // Rollouts differ from each other (the draws are not all the same).
    assert_ne!(whole.rows[0].min_pair_distance, whole.rows[1].min_pair_distance);
    assert_ne!(whole.rows[0].parameters, whole.rows[1].parameters);
    let again = run(&study(&s, 12, Backend::Cpu, 3.0, None));
    assert_eq!(csv(&whole), csv(&again), "repeated");
    for batch in [1, 5, 7] {
        let chunked = run(&study(&s, 12, Backend::Cpu, 3.0, Some(batch)));
        assert_eq!(csv(&whole), csv(&chunked), "batch {batch}");
        assert_eq!(whole.summary.statistics, chunked.summary.statistics, "batch {batch}");
    }
    // A batch of more copies than one CPU task steps (85 of this team: `copies_per_task`) is
    // stepped in parts on several threads: the same rows.
    let parts = run(&study(&s, 90, Backend::Cpu, 1.0, None));
    let single = run(&study(&s, 90, Backend::Cpu, 1.0, Some(1)));
    assert_eq!(csv(&parts), csv(&single), "in parts");
}

#[test]
fn a_replayed_rollout_is_the_batch_rollout_bit_for_bit_on_both_backends() {
    // Every randomization is on (the sensing noise too, drawn by the rollout's index), and the
    // batches of 5 put rollouts 7 and 11 at other places of later batches than their own alone.
    let s = goal_swap();
    for backend in [Backend::Cpu, Backend::Gpu] {
        let st = study(&s, 12, backend, 3.0, Some(5));
        let results = run(&st);
        for r in [0, 7, 11] {
            let (drawn, replay) = st.replay(r).unwrap();
            let (row, m) = (&results.rows[r as usize], &replay.metrics);
            let bits = |v: Option<f64>| v.map(f64::to_bits);
            let pairs = [
                ("closest approach", m.min_pair_distance, row.min_pair_distance),
                ("final goal error", m.final_goal_error, row.final_goal_error),
                ("goals reached", m.goals_reached, row.goals_reached),
                ("time to goals", m.time_to_goals, row.time_to_goals),
                ("Lyapunov increase", m.lyapunov_max_increase, row.lyapunov_max_increase),
            ];
            for (name, replayed, batched) in pairs {
                assert_eq!(bits(replayed), bits(batched), "{backend} rollout {r}: {name} {replayed:?} vs {batched:?}");
            }
            assert_eq!(m.collisions, row.collisions);
            // The replay starts from the rollout's drawn state, not the base scenario's.
            assert_eq!(replay.samples[0].q, drawn.positions);
            assert_ne!(drawn.positions, s.positions);
            assert!(replay.samples.len() > 100, "every state is kept");
        }
        let outside = st.replay(12).unwrap_err().to_string();
        assert!(outside.contains("12 is not one of the study's 12 rollouts"), "{outside}");
    }
}

#[test]
fn shards_merged_are_the_unsharded_run() {
    let s = goal_swap();
    let whole = run(&study(&s, 10, Backend::Cpu, 2.0, None));
    let shards: Vec<(String, Results)> = [(0, 3), (2, 3), (1, 3)]
        .iter()
        .map(|&shard| {
            let part = Study { shard, batch: Some(2), ..study(&s, 10, Backend::Cpu, 2.0, None) };
            assert_eq!(part.range().len(), [3, 3, 4][shard.0 as usize]);
            (format!("shard {shard:?}"), run(&part))
        })
        .collect();
    let merged = Results::merge(shards.clone()).unwrap();
    assert_eq!(csv(&merged), csv(&whole));
    assert_eq!(merged.summary.statistics, whole.summary.statistics);
    assert!(merged.summary.complete);
    assert_eq!(merged.summary.rollout_ranges, vec![[0, 10]]);
    // A shard merged twice is refused, and one missing leaves the merge incomplete.
    let twice = Results::merge(vec![shards[0].clone(), shards[0].clone()]).unwrap_err().to_string();
    assert!(twice.contains("more than one"), "{twice}");
    let partial = Results::merge(shards[..2].to_vec()).unwrap();
    assert!(!partial.summary.complete && partial.summary.rollout_ranges == vec![[0, 3], [6, 10]]);
    // Results read back from their files are the same.
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in merged.files().unwrap() {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    assert_eq!(Results::read(dir.path()).unwrap(), merged);
}

#[test]
fn rollout_zero_without_noise_is_the_plain_run() {
    // The table of the built-in with every sigma 0 and no vary.
    let text = Scenario::builtin_text("goal-swap-decentralized", &swarm_rmp::scenario::Size::default()).unwrap();
    let plain = text.split("[montecarlo]").next().unwrap().to_string() + "[montecarlo]\nposition_sigma = 0.0\n";
    let s = Scenario::parse(&plain, "quiet.toml", "quiet").unwrap();
    let options = RunOptions { backend: Backend::Cpu, duration: Some(4.0), ..Default::default() };
    let single = s.run(&options, |_| ()).unwrap().metrics;
    let rows = run(&study(&s, 3, Backend::Cpu, 4.0, None)).rows;
    for row in &rows {
        // The same bits as the run: one copy of the batched pipeline is the run's only copy.
        assert_eq!(row.min_pair_distance, single.min_pair_distance);
        assert_eq!(row.final_goal_error, single.final_goal_error);
        assert_eq!(row.goals_reached, single.goals_reached);
        assert_eq!(row.time_to_goals, single.time_to_goals);
        assert_eq!(row.collisions, single.collisions);
        assert_eq!(row.lyapunov_max_increase, single.lyapunov_max_increase);
        assert_eq!(row.failure, None);
    }
    assert!(single.time_to_goals.is_none() || single.goals_reached == Some(1.0));
}

#[test]
fn the_gpu_agrees_with_the_cpu_rollout_by_rollout() {
    let s = goal_swap();
    let cpu = run(&study(&s, 6, Backend::Cpu, 2.0, None));
    let gpu = run(&study(&s, 6, Backend::Gpu, 2.0, Some(4)));
    assert!(gpu.summary.device.contains("Vulkan") || !gpu.summary.device.is_empty());
    for (c, g) in cpu.rows.iter().zip(&gpu.rows) {
        assert_eq!((c.index, &c.parameters), (g.index, &g.parameters), "the same draws");
        // Float32 over 200 RK4 steps: the equivalence tests' 1e-3 on positions (metres).
        let close = |a: Option<f64>, b: Option<f64>| (a.unwrap() - b.unwrap()).abs() < 1e-3;
        assert!(close(c.min_pair_distance, g.min_pair_distance), "{c:?}\n{g:?}");
        assert!(close(c.final_goal_error, g.final_goal_error), "{c:?}\n{g:?}");
        assert_eq!((c.collisions, &c.failure), (g.collisions, &g.failure));
    }
    // Repeated on the GPU, and in other batches: the same bits.
    let again = run(&study(&s, 6, Backend::Gpu, 2.0, Some(6)));
    assert_eq!(csv(&gpu), csv(&again));
}

#[test]
fn a_gathering_crowd_keeps_within_the_gpus_growing_lists() {
    // circle-swap's 40 robots (on a circle of 1.9 m, within the crowd leaves' 1.8 m search of
    // each other as they meet in the middle) more than double their pairs between Monte
    // Carlo's readbacks (100 steps): the GPU pipeline checks its lists' room every 20 steps and
    // doubles it, so the study runs (it stopped with "ran out of room" before), and every
    // rollout is the CPU's within float32's 1e-3 m.
    let size = swarm_rmp::scenario::Size::of(Some(40), None);
    let s = Scenario::find_sized("circle-swap", &size).unwrap();
    let text =
        format!("{}\n[montecarlo]\nposition_sigma = 0.01\n", Scenario::builtin_text("circle-swap", &size).unwrap());
    let s = Scenario::parse(&text, "circle-swap-40.toml", &s.name).unwrap();
    let cpu = run(&study(&s, 3, Backend::Cpu, 4.0, None));
    let gpu = run(&study(&s, 3, Backend::Gpu, 4.0, None));
    for (c, g) in cpu.rows.iter().zip(&gpu.rows) {
        assert_eq!((&c.failure, &g.failure), (&None, &None));
        assert!((c.min_pair_distance.unwrap() - g.min_pair_distance.unwrap()).abs() < 1e-3, "{c:?}\n{g:?}");
    }
}

/// Two robots at rest `gap` apart under collision avoidance with a 0.2 m safety distance
/// (and a damper); `extra` is appended (a `[montecarlo]` table).
fn pair(gap: f64, extra: &str) -> Scenario {
    let text = format!(
        "framework = \"decentralized\"\ndim = 2\ndt = 0.01\nduration = 3.0\nintegrator = \"euler\"\n\
         [[robot]]\nposition = [0.0, 0.0]\n[[robot]]\nposition = [{gap}, 0.0]\n\
         [[collision]]\npairs = \"all\"\nsafety_distance = 0.2\nalpha = 1e-5\nepsilon = 1e-5\neta = 0.2\n\
         [[damper]]\nrobots = \"all\"\nmetric = 1.0\neta = 1.0\n{extra}"
    );
    Scenario::parse(&text, "pair.toml", "pair").unwrap()
}

#[test]
fn a_swarm_that_always_collides_has_probability_one_and_one_that_never_does_zero() {
    let noise = "[montecarlo]\nposition_sigma = 0.01\n";
    // 0.1 m apart: inside the safety distance from the start.
    let always = run(&study(&pair(0.1, noise), 20, Backend::Cpu, 1.0, None));
    assert!(always.rows.iter().all(|r| r.collided() && r.first_collision_time == Some(0.0)));
    let s = &always.summary.statistics;
    assert_eq!((s.collision_probability, s.collision_ci95), (1.0, wilson(20, 20, Z95)));
    // Newcombe's interval for 20 of 20: [0.8389, 1].
    assert!(s.collision_ci95[1] == 1.0 && (s.collision_ci95[0] - 0.8389).abs() < 1e-4, "{:?}", s.collision_ci95);
    assert_eq!(s.success_probability, 0.0);
    // 3 m apart at rest: never near.
    let never = run(&study(&pair(3.0, noise), 20, Backend::Cpu, 1.0, None));
    let s = &never.summary.statistics;
    assert_eq!((s.collision_probability, s.collision_ci95), (0.0, wilson(0, 20, Z95)));
    assert!(s.collision_ci95[0] == 0.0 && (s.collision_ci95[1] - 0.1611).abs() < 1e-4, "{:?}", s.collision_ci95);
    assert!(never.rows.iter().all(|r| r.first_collision_time.is_none() && r.collisions == Some(0)));
    // No goals: success is no collision and no failure.
    assert_eq!(s.success_probability, 1.0);
}

#[test]
fn failed_rollouts_are_counted_and_the_batch_goes_on() {
    // Velocities of 10^5 m/s leave the divergence bound (1000 × the scenario's extent) within
    // the first readback.
    let wild = pair(3.0, "[montecarlo]\nvelocity_sigma = 1e5\n");
    let results = run(&study(&wild, 4, Backend::Cpu, 3.0, Some(3)));
    assert_eq!(results.rows.len(), 4);
    for row in &results.rows {
        let failure = row.failure.as_deref().unwrap();
        assert!(failure.contains("diverged") && failure.contains("step 100"), "{failure}");
        assert!(!row.succeeded() && row.min_pair_distance.is_none());
    }
    assert_eq!(results.summary.statistics.failures, 4);
    assert_eq!(results.summary.statistics.success_probability, 0.0);
    assert!(results.summary.complete);
}

#[test]
fn a_failed_rollout_is_kept_up_to_its_failure() {
    // The study reads states back every 100 steps; a rollout rerun alone reads every step
    // back, so its divergence is found at the first step beyond the bound (3,000 m at
    // 10^5 m/s and dt 0.01 s: within a few steps) and the states before it are kept.
    let wild = pair(3.0, "[montecarlo]\nvelocity_sigma = 1e5\n");
    let study = study(&wild, 4, Backend::Cpu, 3.0, Some(3));
    let results = run(&study);
    let kept = study.keep(&results, 2, &serde_json::Value::Null);
    assert_eq!(kept.len(), 2);
    for k in &kept {
        assert!(k.row.failure.is_some() && k.warning().is_none(), "{:?}", k.warning());
        let (scenario, partial, outputs) = k.rerun.as_ref().unwrap();
        let summary: serde_json::Value = serde_json::from_str(&outputs.summary).unwrap();
        let failure = summary["failure"].as_str().unwrap();
        assert!(failure.contains("diverged at step"), "{failure}");
        let step: usize = failure.split("at step ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
        // Every state before the failing step, finite, and none after it.
        assert_eq!(partial.samples.len(), step, "states 0 to {} kept", step - 1);
        assert!(partial.samples.iter().all(|s| s.q.iter().chain(s.qd.iter()).all(|c| c.is_finite())));
        assert_eq!(summary["steps"], step - 1);
        assert_eq!(partial.samples.last().unwrap().t, (step - 1) as f64 * 0.01);
        assert!(outputs.warnings[0].starts_with("the run failed: the integration diverged"), "{:?}", outputs.warnings);
        assert!(outputs.outcome.starts_with("failed, states kept up to its failure"), "{}", outputs.outcome);
        // Its files are a run directory's, the viewer included.
        let names: Vec<&str> = outputs.files.iter().map(|f| f.0).collect();
        assert!(names.contains(&"viewer.html") && names.contains(&"trajectory.csv"), "{names:?}");
        assert_eq!(scenario.robots(), 2);
        // Replayed alone it fails the same way (the error, beside the same outputs).
        let ((_, again, _), error) = study.replay_to_failure(k.row.index, serde_json::Value::Null).unwrap();
        assert!(error.is_some_and(|e| e.to_string().contains("diverged")));
        assert_eq!(again.samples, partial.samples);
    }
}

#[test]
fn a_stopped_study_keeps_its_finished_batches() {
    let s = goal_swap();
    let stop = AtomicBool::new(false);
    let results = study(&s, 9, Backend::Cpu, 1.0, Some(3))
        .run(
            |done| {
                if done >= 3.0 {
                    stop.store(true, Ordering::Relaxed)
                }
            },
            &stop,
        )
        .unwrap();
    assert!(!results.summary.complete);
    assert_eq!(results.rows.iter().map(|r| r.index).collect::<Vec<_>>(), [0, 1, 2]);
    assert_eq!(results.summary.rollout_ranges, vec![[0, 3]]);
}

#[test]
fn bad_montecarlo_tables_are_named() {
    let base = Scenario::builtin_text("goal-swap-decentralized", &swarm_rmp::scenario::Size::default()).unwrap();
    let base = base.split("\n# Monte Carlo").next().unwrap().to_string();
    // The message of `table` after the scenario, and the line of `marker`'s last occurrence.
    let error = |table: &str, marker: &str| {
        let text = format!("{base}\n{table}");
        let line = text[..text.rfind(marker).unwrap()].matches('\n').count() + 1;
        (Scenario::parse(&text, "mc.toml", "mc").unwrap_err().to_string(), line)
    };
    let cases: [(&str, &str, &[&str]); 8] = [
        ("[montecarlo]\nposition_sigma = 0.1\ncolour = 1\n", "colour", &["colour"]),
        ("[montecarlo]\ngoal_sigma = -0.1\n", "goal_sigma", &["not less than 0"]),
        (
            "[montecarlo]\n[[montecarlo.vary]]\ntable = \"goal\"\nkey = \"gain\"\nrange = [1.0, 2.0]\n",
            "key",
            &["`key`", "gain", "w_u"],
        ),
        (
            "[montecarlo]\n[[montecarlo.vary]]\ntable = \"goal\"\nindex = 3\nkey = \"eta\"\nrange = [1.0, 2.0]\n",
            "index",
            &["`index`", "3 [[goal]]", "out of range"],
        ),
        (
            "[montecarlo]\n[[montecarlo.vary]]\ntable = \"collision\"\nkey = \"eta\"\nrange = [0.3, 0.1]\n",
            "range",
            &["`range`", "lo < hi"],
        ),
        (
            "[montecarlo]\n[[montecarlo.vary]]\ntable = \"collision\"\nkey = \"eta\"\nrange = [0.3, 0.3]\n",
            "range",
            &["`range`"],
        ),
        (
            "[montecarlo]\n[[montecarlo.vary]]\ntable = \"goal\"\nkey = \"metric\"\nrange = [1.0, 2.0]\n",
            "range",
            &["goal[0].metric", "goal kind"],
        ),
        (
            "[montecarlo]\n[[montecarlo.vary]]\ntable = \"wheel\"\nkey = \"eta\"\nrange = [1.0, 2.0]\n",
            "wheel",
            &["wheel"],
        ),
    ];
    for (table, marker, words) in cases {
        let (message, line) = error(table, marker);
        assert!(message.starts_with("mc.toml: ") && message.contains(&format!("line {line}")), "{message}");
        for w in words {
            assert!(message.contains(w), "expected `{w}` in: {message}");
        }
    }
}

#[test]
fn each_varied_parameter_is_drawn_against_the_outcome() {
    // goal-swap-decentralized varies the collision leaf's eta: parameters.svg has its panel,
    // a dot per rollout that did not fail, green or red as it succeeded, and study.html shows it.
    let s = goal_swap();
    let results = run(&study(&s, 40, Backend::Cpu, 3.0, None));
    let files = results.files().unwrap();
    let svg = String::from_utf8(files.iter().find(|f| f.0 == "parameters.svg").unwrap().1.clone()).unwrap();
    assert!(svg.contains(">collision[0].eta<"), "{svg}");
    let dots = svg.matches("<circle ").count();
    assert_eq!(dots, results.rows.iter().filter(|r| r.min_pair_distance.is_some()).count());
    let good = results.rows.iter().filter(|r| r.succeeded()).count();
    assert!(svg.contains(&format!("40 rollouts: green succeeded, red not ({})", 40 - good)), "{svg}");
    let page = String::from_utf8(files.iter().find(|f| f.0 == "study.html").unwrap().1.clone()).unwrap();
    assert!(page.contains("varied parameters against the closest approach"));
    // Nothing varied: no such figure.
    let pair = pair(3.0, "[montecarlo]\nposition_sigma = 0.01\n");
    let plain = run(&study(&pair, 4, Backend::Cpu, 0.5, None));
    assert!(plain.files().unwrap().iter().all(|f| f.0 != "parameters.svg"));
}

#[test]
fn a_ground_robots_start_and_goal_move_in_its_plane_only() {
    // mixed-team-3d: position noise 0.05 m and goal noise 0.02 m on every coordinate of a
    // drone; a ground robot's height stays exactly, its plane's coordinates move.
    let base = Scenario::builtin("mixed-team-3d").unwrap();
    let montecarlo = base.montecarlo.clone().unwrap();
    let (s, _) = swarm_rmp::montecarlo::draw::rollout(&base, &montecarlo, 7, 3).unwrap();
    for r in 0..6 {
        let moved = |c: usize| s.positions[3 * r + c] - base.positions[3 * r + c];
        assert!(moved(0) != 0.0 && moved(1) != 0.0, "robot {r}");
        assert_eq!(moved(2) == 0.0, r < 3, "robot {r}: its height moved by {}", moved(2));
    }
    let team = s.team().unwrap();
    for (k, goal) in team.subtasks().iter().filter_map(|t| t.goal()).enumerate() {
        let z = goal.position(0.0)[2];
        assert_eq!(z == base.positions[3 * k + 2], k < 3, "goal {k} at z = {z}");
    }
}

#[test]
fn rollouts_of_robots_with_headings_are_the_same_whatever_the_batch_and_replayed() {
    // robotarium-formation's unicycles with position noise, and the goal swap with a look-ahead
    // robot: each rollout's row is the same in batches of 1, 3 and all, and its replay's
    // metrics are its row's, bit for bit, on the CPU and the GPU.
    let look_ahead = {
        let text = Scenario::builtin_text("goal-swap-decentralized", &swarm_rmp::scenario::Size::default()).unwrap();
        Scenario::parse(&text.replacen("[[robot]]\n", "[[robot]]\nkind = \"look-ahead\"\n", 1), "la.toml", "la")
            .unwrap()
    };
    let mut formation = Scenario::builtin("robotarium-formation").unwrap();
    formation.montecarlo = look_ahead.montecarlo.clone();
    for s in [&formation, &look_ahead] {
        let duration = 100.0 * s.dt;
        for backend in [Backend::Cpu, Backend::Gpu] {
            let whole = run(&study(s, 6, backend, duration, None));
            assert_ne!(whole.rows[0].min_pair_distance, whole.rows[1].min_pair_distance, "{}", s.name);
            for batch in [1, 3] {
                let chunked = run(&study(s, 6, backend, duration, Some(batch)));
                assert_eq!(csv(&whole), csv(&chunked), "{} on {backend}, batch {batch}", s.name);
            }
            let st = study(s, 6, backend, duration, Some(3));
            let (_, replay) = st.replay(4).unwrap();
            let bits = |v: Option<f64>| v.map(f64::to_bits);
            let row = &whole.rows[4];
            assert_eq!(bits(replay.metrics.min_pair_distance), bits(row.min_pair_distance), "{} on {backend}", s.name);
            assert_eq!(bits(replay.metrics.final_goal_error), bits(row.final_goal_error), "{} on {backend}", s.name);
        }
    }
}
