//! A scenario's policy for a user's own loop (`swarm_rmp::LoopPolicy`, what the Python package's
//! `policy.accel` calls): at the initial state it gives the bits of the one-shot solve on
//! every backend; at other states and times the reference's accelerations; a state is used
//! only in its own call; bad states are named. And a run that its step callback stops.

mod common;

use common::Rng;
use nalgebra::DVector;
use swarm_rmp::scenario::RunOptions;
use swarm_rmp::sim::{Backend, Stoppable};
use swarm_rmp::LoopPolicy;
use swarm_rmp::{Error, Framework, Scenario};

fn accel(policy: &mut LoopPolicy, x: &DVector<f64>, v: &DVector<f64>, t: f64) -> Vec<f64> {
    let mut a = vec![0.0; x.len()];
    policy.accel(x.as_slice(), v.as_slice(), t, &mut a).unwrap();
    a
}

#[test]
fn at_the_initial_state_it_is_the_one_shot_solve_on_every_backend() {
    for name in ["goal-swap-decentralized", "formation-rmpa", "cyclic-pursuit", "potential-equivalence-baseline"] {
        let s = Scenario::builtin(name).unwrap();
        let framework = s.run_framework(&RunOptions::default()).unwrap();
        for backend in [Backend::Reference, Backend::Cpu, Backend::Gpu] {
            let mut policy = LoopPolicy::new(&s, framework, backend, None).unwrap();
            let (once, _) = s.initial_solve_on(framework, backend, None).unwrap();
            assert_eq!(accel(&mut policy, &s.positions, &s.velocities, 0.0), once.as_slice(), "{name} on {backend}");
        }
    }
}

#[test]
fn at_other_states_and_times_it_is_the_reference() {
    let s = Scenario::builtin("cyclic-pursuit").unwrap();
    let mut rng = Rng::new(3);
    for framework in [Framework::Centralized, Framework::Decentralized] {
        let mut reference = LoopPolicy::new(&s, framework, Backend::Reference, None).unwrap();
        let mut cpu = LoopPolicy::new(&s, framework, Backend::Cpu, None).unwrap();
        let states: Vec<_> = (0..3)
            .map(|_| {
                (&s.positions + rng.vector(s.positions.len(), -0.05, 0.05), rng.vector(s.positions.len(), -0.3, 0.3))
            })
            .collect();
        let first = accel(&mut cpu, &states[0].0, &states[0].1, 0.4);
        for (k, (x, v)) in states.iter().enumerate() {
            let t = 0.4 + k as f64;
            let (exact, fast) = (accel(&mut reference, x, v, t), accel(&mut cpu, x, v, t));
            // The CPU pipeline is the reference's arithmetic in another order: agreement to
            // rounding, scaled by the largest acceleration.
            let scale = exact.iter().fold(1.0f64, |m, a| m.max(a.abs()));
            assert!(exact.iter().zip(&fast).all(|(a, b)| (a - b).abs() <= 1e-10 * scale), "{framework}, state {k}");
        }
        // A state is used in its own call only: the first again gives its bits again.
        assert_eq!(accel(&mut cpu, &states[0].0, &states[0].1, 0.4), first);
    }
}

#[test]
fn bad_states_are_named() {
    let s = Scenario::builtin("goal-swap-decentralized").unwrap();
    let mut policy = LoopPolicy::new(&s, Framework::Decentralized, Backend::Cpu, None).unwrap();
    let (x, mut v) = (s.positions.as_slice().to_vec(), s.velocities.as_slice().to_vec());
    let mut a = vec![0.0; x.len()];
    v[3] = f64::NAN;
    let err = policy.accel(&x, &v, 0.0, &mut a).unwrap_err();
    assert_eq!(err.to_string(), "invalid v: robot 1, coordinate 1 is NaN");
    let err = policy.accel(&x[..4], &v, 0.0, &mut a).unwrap_err();
    assert!(matches!(err, Error::Dimension { expected: 6, got: 4, .. }), "{err}");
    let err = LoopPolicy::new(&s, Framework::Decentralized, Backend::Reference, Some(swarm_rmp::batch::Precision::F32));
    assert!(err.is_err_and(|e| e.to_string().contains("the reference computes in f64 only")));
}

#[test]
fn a_step_callback_can_stop_a_run_with_its_error() {
    let s = Scenario::builtin("goal-swap-decentralized").unwrap();
    for backend in [Backend::Reference, Backend::Cpu] {
        let mut last = 0;
        let stop = |k: usize| {
            last = k;
            match k {
                5 => Err(Error::Invalid { what: "run".into(), message: "interrupted".into() }),
                _ => Ok(()),
            }
        };
        let err = s.run(&RunOptions { backend, ..Default::default() }, Stoppable(stop)).unwrap_err();
        assert_eq!(err.to_string(), "invalid run: interrupted");
        assert_eq!(last, 5, "{backend}");
    }
}

#[test]
fn a_look_ahead_robot_is_refused_with_the_same_message_on_every_backend() {
    // Its acceleration depends on its heading and turn rate, which accel(x, v, t) does not take.
    let text = Scenario::builtin_text("goal-swap-rmpa", &swarm_rmp::scenario::Size::default()).unwrap();
    let text = text.replacen("[[robot]]\n", "[[robot]]\nkind = \"look-ahead\"\n", 1);
    let s = Scenario::parse(&text, "swap.toml", "swap").unwrap();
    let messages: Vec<String> = [Backend::Reference, Backend::Cpu, Backend::Gpu]
        .into_iter()
        .map(|backend| match LoopPolicy::new(&s, Framework::Centralized, backend, None) {
            Ok(_) => panic!("{backend}: a look-ahead robot's policy was opened"),
            Err(e) => e.to_string(),
        })
        .collect();
    assert!(messages[0].contains("robot 0") && messages[0].contains("heading and turn rate"), "{}", messages[0]);
    assert!(messages.iter().all(|m| *m == messages[0]), "{messages:?}");
}
