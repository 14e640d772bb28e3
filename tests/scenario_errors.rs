//! Malformed scenario files: each error names the key and its line, and nothing is built.

use swarm_rmp::scenario::BUILTINS;
use swarm_rmp::{Framework, Scenario};

const HEAD: &str = "framework = \"centralized\"\ndim = 2\ndt = 0.01\nduration = 1.0\n";
const TWO_ROBOTS: &str = "\n[[robot]]\nposition = [0.0, 0.0]\n\n[[robot]]\nposition = [1.0, 0.0]\n";
const DAMPERS: &str = "\n[[damper]]\nrobots = \"all\"\nmetric = 1.0\neta = 1.0\n";

/// Parses `text` and returns the error message, failing the test if it parsed.
fn error_of(text: &str) -> String {
    match Scenario::parse(text, "test.toml", "test") {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// The error names the file, the line on which `marker` (last) occurs, and every one of `words`.
fn assert_names(text: &str, marker: &str, words: &[&str]) {
    let line = text[..text.rfind(marker).expect("marker is in the text")].matches('\n').count() + 1;
    let message = error_of(text);
    assert!(message.starts_with("test.toml: "), "{message}");
    assert!(message.contains(&format!("line {line}")), "expected line {line} in: {message}");
    for w in words {
        assert!(message.contains(w), "expected `{w}` in: {message}");
    }
}

#[test]
fn every_builtin_parses_and_has_leaves() {
    for (name, _) in BUILTINS {
        let s = Scenario::builtin(name).unwrap();
        assert!(s.initial_acceleration(s.framework).unwrap().iter().all(|a| a.is_finite()), "{name}");
    }
    assert!(Scenario::builtin("nope").unwrap_err().to_string().contains("formation-rmpa"));
}

#[test]
fn unknown_keys_are_named() {
    assert_names(&format!("{HEAD}colour = 3\n{TWO_ROBOTS}{DAMPERS}"), "colour", &["colour"]);
    assert_names(
        &format!("{HEAD}{TWO_ROBOTS}\n[[damper]]\nrobots = \"all\"\nmetric = 1.0\neta = 1.0\ngain = 2.0\n"),
        "gain",
        &["gain"],
    );
}

#[test]
fn missing_keys_are_named() {
    assert_names(
        &format!("framework = \"centralized\"\ndim = 2\nduration = 1.0\n{TWO_ROBOTS}{DAMPERS}"),
        "framework",
        &["dt"],
    );
    // A missing `framework` has no line to point at: the message says what to add instead.
    let err = Scenario::parse(&format!("dim = 2\ndt = 0.01\nduration = 1.0\n{TWO_ROBOTS}{DAMPERS}"), "f.toml", "f")
        .unwrap_err()
        .to_string();
    assert!(err.contains("missing top-level key `framework`") && !err.contains("line 1"), "{err}");
    let goal = "\n[[goal]]\nkind = \"b\"\nrobot = 0\ntarget = [1.0, 1.0]\nmetric = 1.0\nalpha = 1.0\n";
    assert_names(&format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{goal}"), "[[goal]]", &["eta", "goal kind \"b\""]);
}

#[test]
fn wrong_types_are_named() {
    assert_names("framework = \"centralized\"\ndim = 2\ndt = \"fast\"\nduration = 1.0\n", "dt", &["string", "fast"]);
    assert_names(
        "framework = \"sideways\"\ndim = 2\ndt = 0.1\nduration = 1.0\n",
        "framework",
        &["sideways", "centralized"],
    );
    assert_names(
        &format!("{HEAD}{TWO_ROBOTS}\n[[damper]]\nrobots = \"some\"\nmetric = 1.0\neta = 1.0\n"),
        "robots",
        &["\"all\"", "some"],
    );
}

#[test]
fn robot_indices_out_of_range_are_named() {
    assert_names(
        &format!("{HEAD}{TWO_ROBOTS}\n[[damper]]\nrobots = [0, 2]\nmetric = 1.0\neta = 1.0\n"),
        "robots",
        &["robots", "robot index 2"],
    );
    let goal = "\n[[goal]]\nkind = \"b\"\nrobot = 5\ntarget = [1.0, 1.0]\nmetric = 1.0\nalpha = 1.0\neta = 1.0\n";
    assert_names(&format!("{HEAD}{TWO_ROBOTS}{goal}"), "robot = 5", &["robot", "robot index 5"]);
    let distance = "\n[[distance]]\nkind = \"a\"\nedges = [[0, 1], [1, 7]]\nmetric = 1.0\neta = 1.0\n";
    assert_names(&format!("{HEAD}{TWO_ROBOTS}{distance}"), "edges", &["edges", "robot index 7"]);
    let collision =
        "\n[[collision]]\npairs = [[1, 1]]\nsafety_distance = 0.2\nalpha = 1e-5\nepsilon = 1e-8\neta = 0.2\n";
    assert_names(&format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{collision}"), "pairs", &["pairs", "itself"]);
}

#[test]
fn dimension_mismatches_are_named() {
    assert_names(
        &format!("{HEAD}\n[[robot]]\nposition = [0.0, 0.0, 1.0]\n{DAMPERS}"),
        "position",
        &["position", "expected 2 coordinates"],
    );
    let obstacle =
        "\n[[obstacle]]\ncenter = [0.0]\nradius = 0.3\nrobots = \"all\"\nalpha = 1e-5\nepsilon = 0.2\neta = 0.0\n";
    assert_names(&format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{obstacle}"), "center", &["center"]);
    assert_names(
        &format!("framework = \"centralized\"\ndim = 4\ndt = 0.01\nduration = 1.0\n{TWO_ROBOTS}"),
        "dim",
        &["dim", "2 or 3"],
    );
}

#[test]
fn non_finite_and_out_of_domain_numbers_are_named() {
    assert_names(&HEAD.replace("duration = 1.0", "duration = nan"), "duration", &["duration", "finite"]);
    assert_names(&format!("{HEAD}\n[[robot]]\nposition = [0.0, inf]\n{DAMPERS}"), "position", &["position", "finite"]);
    assert_names(&HEAD.replace("dt = 0.01", "dt = -0.01"), "dt", &["dt", "greater than 0"]);
    assert_names(
        &format!("{HEAD}{TWO_ROBOTS}\n[[damper]]\nrobots = \"all\"\nmetric = 1.0\neta = -1.0\n"),
        "eta",
        &["eta", "not less than 0"],
    );
    // A collision's or an obstacle's closing weight (§3.2.2): negative or not finite.
    let collision =
        "\n[[collision]]\npairs = \"all\"\nsafety_distance = 0.2\nalpha = 1e-5\nepsilon = 1e-5\neta = 0.2\n";
    for bad in ["-0.5", "nan"] {
        let text = format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{collision}closing_weight = {bad}\n");
        assert_names(&text, "closing_weight", &[if bad == "nan" { "finite" } else { "not less than 0" }]);
        let obstacle = "\n[[obstacle]]\ncenter = [0.5, 1.0]\nradius = 0.2\nrobots = \"all\"\nalpha = 1e-5\nepsilon = 0.2\neta = 0.0\n";
        let text = format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{obstacle}closing_weight = {bad}\n");
        assert_names(&text, "closing_weight", &[if bad == "nan" { "finite" } else { "not less than 0" }]);
    }
    // A collision's gyroscopic weight (§3.2.3): not finite, without a cutoff, or on an obstacle
    // (pairs only).
    let text = format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{collision}cutoff = 1.0\ngyroscopic = inf\n");
    assert_names(&text, "gyroscopic", &["finite"]);
    let text = format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{collision}gyroscopic = 1.0\n");
    assert_names(&text, "gyroscopic", &["cutoff", "give it a `cutoff`"]);
    let obstacle =
        "\n[[obstacle]]\ncenter = [0.5, 1.0]\nradius = 0.2\nrobots = \"all\"\nalpha = 1e-5\nepsilon = 0.2\neta = 0.0\n";
    assert_names(&format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{obstacle}gyroscopic = 1.0\n"), "gyroscopic", &["unknown field"]);
    // Its anticipation (§3.2.4): a horizon and a reach that are not positive and finite, a
    // horizon without a gyroscopic weight, a reach without a horizon, and on an obstacle.
    let gyro = format!("{collision}cutoff = 1.0\ngyroscopic = 1.0\n");
    for bad in ["0.0", "-1.0", "inf"] {
        let rule = if bad == "inf" { "finite" } else { "greater than 0" };
        assert_names(&format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{gyro}anticipation = {bad}\n"), "anticipation", &[rule]);
        let text = format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{gyro}anticipation = 2.0\nanticipation_reach = {bad}\n");
        assert_names(&text, "anticipation_reach", &[rule]);
    }
    let text = format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{collision}cutoff = 1.0\nanticipation = 2.0\n");
    assert_names(&text, "anticipation", &["gyroscopic pair force", "give it a `gyroscopic` weight"]);
    let text = format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{gyro}anticipation_reach = 2.0\n");
    assert_names(&text, "anticipation_reach", &["has none", "give it an `anticipation`"]);
    assert_names(
        &format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{obstacle}anticipation = 1.0\n"),
        "anticipation",
        &["unknown field"],
    );
    // A well-formed one is taken as written, its reach 1.5 m unless given.
    let text = format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{gyro}anticipation = 2.0\n");
    let s = swarm_rmp::Scenario::parse(&text, "a.toml", "a").unwrap();
    let leaf = s.team().unwrap().neighbour_collision().unwrap().leaf;
    assert_eq!(leaf.anticipation, Some(swarm_rmp::leaves::Anticipation { horizon: 2.0, reach: 1.5 }));
    // Its frequency bound (§3.2.5): not positive and finite, or on an obstacle (pairs only); a
    // well-formed one is taken as written, on listed pairs as on all pairs within a cutoff.
    for bad in ["0.0", "-100.0", "inf"] {
        let rule = if bad == "inf" { "finite" } else { "greater than 0" };
        assert_names(
            &format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{collision}frequency_bound = {bad}\n"),
            "frequency_bound",
            &[rule],
        );
    }
    let text = format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{obstacle}frequency_bound = 100.0\n");
    assert_names(&text, "frequency_bound", &["unknown field"]);
    let text = format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{gyro}frequency_bound = 100.0\n");
    let s = swarm_rmp::Scenario::parse(&text, "a.toml", "a").unwrap();
    assert_eq!(s.team().unwrap().neighbour_collision().unwrap().leaf.frequency_bound, Some(100.0));
    let text = format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{collision}frequency_bound = 100.0\n");
    let s = swarm_rmp::Scenario::parse(&text, "a.toml", "a").unwrap();
    let listed = s.team().unwrap().subtasks().iter().find_map(|t| match t {
        swarm_rmp::Subtask::Collision { leaf, .. } => Some(leaf.frequency_bound),
        _ => None,
    });
    assert_eq!(listed, Some(Some(100.0)));
}

#[test]
fn inconsistent_tables_are_named() {
    let two_goals = "\n[[goal]]\nkind = \"b\"\nrobot = 0\ntarget = [1.0, 1.0]\ncircle = { center = [0.0, 0.0], radius = 1.0, omega = 0.1 }\nmetric = 1.0\nalpha = 1.0\neta = 1.0\n";
    assert_names(&format!("{HEAD}{TWO_ROBOTS}{two_goals}"), "[[goal]]", &["exactly one of"]);
    let wrong_kind =
        "\n[[goal]]\nkind = \"b\"\nrobot = 0\ntarget = [1.0, 1.0]\nw_u = 10.0\nmetric = 1.0\nalpha = 1.0\neta = 1.0\n";
    assert_names(&format!("{HEAD}{TWO_ROBOTS}{wrong_kind}"), "w_u", &["w_u", "does not apply"]);
    let lengths = "\n[[distance]]\nkind = \"a\"\nedges = [[0, 1]]\nlengths = [0.4, 0.5]\nmetric = 1.0\neta = 1.0\n";
    assert_names(&format!("{HEAD}{TWO_ROBOTS}{lengths}"), "lengths", &["lengths", "2 lengths for 1 edges"]);
    let both = "\n[[potential_controller]]\nedges = [[0, 1]]\neta = 2.0\n";
    assert_names(
        &format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{both}"),
        "[[potential_controller]]",
        &["potential_controller", "not both"],
    );
    assert!(error_of(HEAD).contains("no [[robot]]"));
    assert!(error_of(&format!("{HEAD}{TWO_ROBOTS}")).contains("nothing to run"));
}

#[test]
fn a_robot_with_a_rank_deficient_metric_fails_when_resolved_naming_the_robot() {
    // Robot 1's only leaf is a distance leaf along x: its metric c n nᵀ is singular (not zero,
    // which the zero-metric rule would resolve to a = 0).
    let distance = "\n[[distance]]\nkind = \"a\"\nedges = [[0, 1]]\nmetric = 1.0\neta = 1.0\n";
    let s = Scenario::parse(
        &format!("{HEAD}{TWO_ROBOTS}{distance}\n[[damper]]\nrobots = [0]\nmetric = 1.0\neta = 1.0\n"),
        "test.toml",
        "test",
    )
    .unwrap();
    for framework in [Framework::Centralized, Framework::Decentralized] {
        let err = s.initial_acceleration(framework).unwrap_err().to_string();
        assert!(err.contains("robot 1"), "{err}");
    }
}

#[test]
fn a_robot_without_leaves_does_not_accelerate() {
    let s = Scenario::parse(
        &format!("{HEAD}{TWO_ROBOTS}\n[[damper]]\nrobots = [0]\nmetric = 1.0\neta = 1.0\n"),
        "test.toml",
        "test",
    )
    .unwrap();
    for framework in [Framework::Centralized, Framework::Decentralized] {
        let a = s.initial_acceleration(framework).unwrap();
        assert_eq!(a.as_slice(), &[0.0; 4], "{framework}");
    }
}

#[test]
fn cutoff_and_taper_errors_name_the_key_and_line() {
    // SPEC §3.2.1: `cutoff` > safety distance (or obstacle radius), 0 < `taper` ≤ cutoff − it,
    // the default taper cutoff/4 must fit too, and `taper` needs a `cutoff`.
    let collision = |extra: &str| {
        format!(
            "{HEAD}{TWO_ROBOTS}{DAMPERS}\n[[collision]]\npairs = \"all\"\nsafety_distance = 0.2\nalpha = 1e-5\nepsilon = 1e-8\neta = 0.2\n{extra}"
        )
    };
    assert_names(&collision("cutoff = 0.2\n"), "cutoff", &["cutoff", "safety_distance = 0.2", "got 0.2"]);
    assert_names(&collision("cutoff = 0.25\n"), "cutoff", &["cutoff", "default taper", "give `taper`"]);
    assert_names(&collision("cutoff = 1.0\ntaper = 0.9\n"), "taper", &["taper", "at most", "0.8"]);
    assert_names(&collision("cutoff = 1.0\ntaper = 0.0\n"), "taper", &["taper", "greater than 0"]);
    assert_names(&collision("taper = 0.1\n"), "taper", &["taper", "needs a `cutoff`"]);
    assert_names(&collision("cutoff = -1.0\n"), "cutoff", &["cutoff", "greater than 0"]);
    let obstacle = |extra: &str| {
        format!(
            "{HEAD}{TWO_ROBOTS}{DAMPERS}\n[[obstacle]]\ncenter = [0.0, 2.0]\nradius = 0.3\nrobots = \"all\"\nalpha = 1e-5\nepsilon = 1e-8\neta = 0.0\n{extra}"
        )
    };
    assert_names(&obstacle("cutoff = 0.3\n"), "cutoff", &["cutoff", "radius = 0.3"]);
    assert_names(&obstacle("cutoff = 1.0\ntaper = 0.8\n"), "taper", &["taper", "cutoff − radius"]);
    // Valid: both default and explicit tapers parse, and the leaf carries the cutoff in z.
    for extra in ["cutoff = 1.0\n", "cutoff = 1.0\ntaper = 0.8\n"] {
        Scenario::parse(&collision(extra), "test.toml", "test").unwrap();
    }
    let s = Scenario::parse(&obstacle("cutoff = 1.5\n"), "test.toml", "test").unwrap();
    let team = s.team().unwrap();
    let taper = team
        .subtasks()
        .iter()
        .find_map(|t| match t {
            swarm_rmp::Subtask::Obstacle { leaf, .. } => leaf.taper,
            _ => None,
        })
        .unwrap();
    assert!((taper.end - 4.0).abs() < 1e-15 && (taper.width - 1.25).abs() < 1e-15, "{taper:?}");
}

#[test]
fn radii_errors_name_the_key_and_line() {
    let collision = |d: &str, extra: &str| {
        format!(
            "\n[[collision]]\npairs = \"all\"\nsafety_distance = {d}\nalpha = 0.0\nepsilon = 0.1\neta = 0.1\n{extra}"
        )
    };
    let sized = "\n[[robot]]\nposition = [0.0, 0.0]\nradius = 0.1\n\n[[robot]]\nposition = [1.0, 0.0]\n";
    // The second robot has no radius.
    assert_names(
        &format!("{HEAD}{sized}{DAMPERS}{}", collision("\"radii\"", "")),
        "safety_distance",
        &["robot 1", "`radius`"],
    );
    // A neighbour search's cutoff must exceed its largest pair's radii, summed.
    let large = "\n[[robot]]\nposition = [0.0, 0.0]\nradius = 0.6\n\n[[robot]]\nposition = [2.0, 0.0]\nradius = 0.3\n";
    let cutoff = collision("\"radii\"", "cutoff = 1.0\n");
    assert_names(&format!("{HEAD}{large}{DAMPERS}{cutoff}"), "cutoff", &["largest pair's radii", "1.2"]);
    // And every robot needs its radius there too.
    assert_names(&format!("{HEAD}{sized}{DAMPERS}{cutoff}"), "safety_distance", &["robot 1", "`radius`"]);
    // Neither a number nor "radii".
    assert_names(
        &format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{}", collision("\"radius\"", "")),
        "safety_distance",
        &["\"radii\"", "\"radius\""],
    );
    assert_names(
        &format!("{HEAD}{TWO_ROBOTS}{DAMPERS}{}", collision("-0.2", "")),
        "safety_distance",
        &["greater than 0", "-0.2"],
    );
    // A radius of at most 0.
    let flat = "\n[[robot]]\nposition = [0.0, 0.0]\nradius = 0.0\n";
    assert_names(&format!("{HEAD}{flat}{DAMPERS}"), "radius", &["greater than 0"]);
}

#[test]
fn robot_kind_errors_name_the_key_and_line() {
    let head3 = HEAD.replace("dim = 2", "dim = 3");
    let goal = |target: &str| {
        format!("\n[[goal]]\nkind = \"b\"\nrobot = 0\ntarget = {target}\nmetric = 1.0\nalpha = 1.0\neta = 1.0\n")
    };
    let ground = "\n[[robot]]\nkind = \"ground\"\nposition = [0.0, 0.0, 0.5]\n";
    // An unknown kind.
    assert_names(
        &format!("{head3}\n[[robot]]\nkind = \"unicycle-ish\"\nposition = [0.0, 0.0, 0.0]\n{DAMPERS}"),
        "kind",
        &["unicycle-ish", "`point`", "`ground`", "`unicycle`"],
    );
    // A ground robot in a 2-D team.
    assert_names(
        &format!("{HEAD}\n[[robot]]\nkind = \"ground\"\nposition = [0.0, 0.0]\n{DAMPERS}"),
        "kind",
        &["ground robot", "3-D", "dim = 2"],
    );
    // A ground robot starting with a vertical velocity.
    assert_names(
        &format!(
            "{head3}\n[[robot]]\nkind = \"ground\"\nposition = [0.0, 0.0, 0.0]\nvelocity = [0.1, 0.0, 0.2]\n{DAMPERS}"
        ),
        "velocity",
        &["robot 0", "ground robot", "z must be 0", "0.2"],
    );
    // Its goal off its height, as a target, a circle's centre or a cycle's point.
    assert_names(
        &format!("{head3}{ground}{DAMPERS}{}", goal("[1.0, 0.0, 0.0]")),
        "target",
        &["robot 0", "height 0.5", "z = 0"],
    );
    let circle = "\n[[goal]]\nkind = \"b\"\nrobot = 0\nmetric = 1.0\nalpha = 1.0\neta = 1.0\n[goal.circle]\ncenter = [0.0, 0.0, 1.0]\nradius = 1.0\nomega = 0.5\n";
    assert_names(&format!("{head3}{ground}{DAMPERS}{circle}"), "center", &["circle.center", "height 0.5", "z = 1"]);
    let cycle = "\n[[goal]]\nkind = \"b\"\nrobot = 0\nmetric = 1.0\nalpha = 1.0\neta = 1.0\n[goal.cycle]\ntolerance = 0.1\npoints = [[0.0, 0.0, 0.5], [1.0, 0.0, 0.7]]\n";
    assert_names(&format!("{head3}{ground}{DAMPERS}{cycle}"), "points", &["cycle.points", "z = 0.7"]);
    // The potential controller drives point robots only.
    let potential = "\n[[potential_controller]]\nedges = [[0, 1]]\neta = 1.0\n";
    let two = "\n[[robot]]\nkind = \"ground\"\nposition = [0.0, 0.0, 0.0]\n\n[[robot]]\nposition = [1.0, 0.0, 0.0]\n";
    assert_names(
        &format!("{head3}{two}{potential}"),
        "[[potential_controller]]",
        &["robot 0", "ground robot", "point robots"],
    );
    // At its height and in its plane, it is accepted.
    let fine = format!("{head3}{ground}{DAMPERS}{}", goal("[1.0, 0.0, 0.5]"));
    let s = Scenario::parse(&fine, "test.toml", "test").unwrap();
    assert_eq!(s.team().unwrap().kinds(), &[swarm_rmp::RobotKind::Ground]);
}

#[test]
fn unicycle_errors_name_the_key_and_line() {
    let head3 = HEAD.replace("dim = 2", "dim = 3");
    // A unicycle in a 3-D team.
    assert_names(
        &format!("{head3}\n[[robot]]\nkind = \"unicycle\"\nposition = [0.0, 0.0, 0.0]\n{DAMPERS}"),
        "kind",
        &["unicycle robot", "2-D", "dim = 3"],
    );
    // A unicycle's key on a point robot (an extra key for its kind).
    assert_names(
        &format!("{HEAD}\n[[robot]]\nposition = [0.0, 0.0]\nlook_ahead = 0.05\n{DAMPERS}"),
        "look_ahead",
        &["only a unicycle robot or a look-ahead robot has a look_ahead", "robot 0", "point robot"],
    );
    assert_names(
        &format!("{HEAD}\n[[robot]]\nposition = [0.0, 0.0]\nheading = 1.0\n{DAMPERS}"),
        "heading",
        &["only a unicycle robot or a look-ahead robot has a heading"],
    );
    // Limits of at most 0, and a heading that is not a number.
    for key in ["look_ahead", "max_speed", "max_turn"] {
        assert_names(
            &format!("{HEAD}\n[[robot]]\nkind = \"unicycle\"\nposition = [0.0, 0.0]\n{key} = 0.0\n{DAMPERS}"),
            key,
            &["greater than 0"],
        );
    }
    assert_names(
        &format!("{HEAD}\n[[robot]]\nkind = \"unicycle\"\nposition = [0.0, 0.0]\nheading = nan\n{DAMPERS}"),
        "heading",
        &["finite"],
    );
    // A unicycle's limit on a look-ahead robot, and a look-ahead robot's damping below 0.
    let look = "\n[[robot]]\nkind = \"look-ahead\"\nposition = [0.0, 0.0]\n";
    assert_names(
        &format!("{HEAD}{look}max_speed = 0.2\n{DAMPERS}"),
        "max_speed",
        &["only a unicycle robot has a max_speed", "look-ahead robot"],
    );
    assert_names(&format!("{HEAD}{look}axle_damping = -0.1\n{DAMPERS}"), "axle_damping", &["-0.1"]);
    assert_names(
        &format!("{HEAD}\n[[robot]]\nkind = \"unicycle\"\nposition = [0.0, 0.0]\nturn_metric = 0.1\n{DAMPERS}"),
        "turn_metric",
        &["only a look-ahead robot has a turn_metric", "unicycle robot"],
    );
    // A unicycle's keys, and the Robotarium's defaults where they are absent.
    let one = format!(
        "{HEAD}\n[[robot]]\nkind = \"unicycle\"\nposition = [0.0, 0.0]\nheading = 1.5\nmax_turn = 2.0\n{DAMPERS}"
    );
    let s = Scenario::parse(&one, "test.toml", "test").unwrap();
    let u = swarm_rmp::Unicycle { heading: 1.5, max_turn: 2.0, ..Default::default() };
    assert_eq!(s.team().unwrap().kinds(), &[swarm_rmp::RobotKind::Unicycle(u)]);
    assert_eq!((u.look_ahead, u.max_speed), (0.05, 0.2));
}
