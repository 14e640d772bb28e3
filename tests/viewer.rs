//! The viewer: its embedded states decode to the trajectory within the quantization bound, and
//! in a real browser (headless Chromium) each robot is drawn in its colour where it is, the
//! background is empty elsewhere, a pair inside its safety distance is ringed in red, and the
//! console has no error; 2-D, 3-D and a 10⁴-robot swarm (its time to first frame reported).
//!
//! Chromium is Debian's `chromium` (or `SWARM_RMP_CHROMIUM`); where it is missing the browser
//! tests say so and pass, except under CI (`CI` set), where they fail.

use std::path::{Path, PathBuf};
use std::process::Command;

use base64::Engine;
use serde_json::Value;
use swarm_rmp::outputs::RunOutputs;
use swarm_rmp::scenario::RunOptions;
use swarm_rmp::sim::Sample;
use swarm_rmp::Scenario;

/// Two robots passing each other 0.1 m apart with nothing to part them, and a third standing
/// still away from them, which avoids robot 0 (so that the scenario has a safety distance,
/// 0.18 m, which robots 0 and 1 do not keep).
const PASSING: &str = r#"
description = "two robots pass inside their safety distance"
framework = "decentralized"
dim = 2
dt = 0.01
duration = 2.0
integrator = "rk4"

[[robot]]
position = [-1.0, 0.05]
velocity = [1.0, 0.0]

[[robot]]
position = [1.0, -0.05]
velocity = [-1.0, 0.0]

[[robot]]
position = [0.0, 1.0]

[[collision]]
pairs = [[0, 2]]
safety_distance = 0.18
alpha = 1e-5
epsilon = 1e-5
eta = 0.2

[[damper]]
robots = "all"
metric = 1.0
eta = 0.0
"#;

/// A 3-D team of four robots going to goals.
const THREE_D: &str = r#"
framework = "decentralized"
dim = 3
dt = 0.01
duration = 3.0
integrator = "rk4"

[[robot]]
position = [0.0, 0.0, 0.0]
[[robot]]
position = [1.0, 0.0, 0.5]
[[robot]]
position = [0.0, 1.0, 1.0]
[[robot]]
position = [1.0, 1.0, 1.5]

[[collision]]
pairs = "all"
safety_distance = 0.18
alpha = 1e-5
epsilon = 1e-5
eta = 0.2

[[goal]]
kind = "b"
robot = 0
target = [1.0, 1.0, 1.0]
metric = 1.0
alpha = 1.0
eta = 2.0

[[goal]]
kind = "b"
robot = 3
target = [0.0, 0.0, 0.5]
metric = 1.0
alpha = 1.0
eta = 2.0

[[damper]]
robots = "all"
metric = 0.01
eta = 0.01
"#;

/// The run of `scenario`, its viewer written into `dir`.
fn viewer(scenario: &Scenario, dir: &Path) -> (swarm_rmp::sim::Run, PathBuf, String) {
    let options = RunOptions::default();
    let run = scenario.run(&options, |_| {}).unwrap();
    let outputs = RunOutputs::new(scenario, &options, Value::Null, &run, 0.0).unwrap();
    let html = String::from_utf8(outputs.files.iter().find(|f| f.0 == "viewer.html").unwrap().1.clone()).unwrap();
    let path = dir.join("viewer.html");
    std::fs::write(&path, &html).unwrap();
    (run, path, html)
}

fn scenario(text: &str, name: &str) -> Scenario {
    Scenario::parse(text, name, name).unwrap()
}

/// The page's data object.
fn data(html: &str) -> Value {
    let start = html.find(r#"<script id="data" type="application/json">"#).unwrap();
    let body = &html[start..];
    let body = &body[body.find('>').unwrap() + 1..body.find("</script>").unwrap()];
    serde_json::from_str(&body.replace("<\\/", "</")).unwrap()
}

#[test]
fn embedded_states_decode_to_the_trajectory_within_half_a_level() {
    let dir = tempfile::tempdir().unwrap();
    for (text, name) in [(PASSING, "passing"), (THREE_D, "three-d")] {
        let scenario = scenario(text, name);
        let (run, _, html) = viewer(&scenario, dir.path());
        let d = data(&html);
        let dim = d["dim"].as_u64().unwrap() as usize;
        let robots = d["robots"].as_u64().unwrap() as usize;
        assert_eq!((dim, robots, d["stride"].as_u64()), (scenario.dim, scenario.robots(), Some(1)));
        let bytes = base64::engine::general_purpose::STANDARD.decode(d["levels"].as_str().unwrap()).unwrap();
        let levels: Vec<u16> = bytes.chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]])).collect();
        let times: Vec<f64> = d["times"].as_array().unwrap().iter().map(|t| t.as_f64().unwrap()).collect();
        assert_eq!(levels.len(), times.len() * robots * dim);
        assert_eq!((times[0], *times.last().unwrap()), (run.track[0].t, run.track.last().unwrap().t));
        let (min, span) = (&d["min"], &d["span"]);
        let mut worst: f64 = 0.0;
        for (f, &t) in times.iter().enumerate() {
            let sample: &Sample = run.track.iter().find(|s| s.t == t).expect("a frame is a kept state");
            for r in 0..robots {
                for a in 0..dim {
                    let span = span[a].as_f64().unwrap();
                    let decoded = min[a].as_f64().unwrap() + levels[(f * robots + r) * dim + a] as f64 / 65535.0 * span;
                    // Half a level, and f64 rounding of the affine map.
                    worst = worst.max((decoded - sample.q[r * dim + a]).abs() / (0.5 * span / 65535.0 + 1e-12));
                }
            }
        }
        assert!(worst <= 1.0, "{name}: a coordinate is {worst} half-levels off");
    }
}

/// Chromium, or `None` (said) where it is missing outside CI.
fn chromium() -> Option<String> {
    let program = std::env::var("SWARM_RMP_CHROMIUM").unwrap_or_else(|_| "chromium".into());
    if Command::new(&program).arg("--version").output().is_ok_and(|o| o.status.success()) {
        return Some(program);
    }
    assert!(std::env::var_os("CI").is_none(), "{program} is missing: the test command installs Debian's chromium");
    eprintln!("skipping the browser test: {program} is missing (apt-get install chromium)");
    None
}

/// What the page showed at fragment `fragment`: its probe (the drawn robots' pixels) and its
/// screenshot, and the console's error lines.
fn browse(
    program: &str,
    page: &Path,
    fragment: &str,
    size: (u32, u32),
) -> (Value, png::OutputInfo, Vec<u8>, Vec<String>) {
    let url = format!("file://{}#{fragment}", page.display());
    let common = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--force-device-scale-factor=1",
        "--hide-scrollbars",
        "--enable-logging=stderr",
        "--v=0",
    ];
    let window = format!("--window-size={},{}", size.0, size.1);
    let dom = Command::new(program).args(common).arg(&window).arg("--dump-dom").arg(&url).output().unwrap();
    assert!(dom.status.success(), "chromium --dump-dom failed: {}", String::from_utf8_lossy(&dom.stderr));
    let html = String::from_utf8_lossy(&dom.stdout);
    let probe = &html[html.find(r#"<pre id="probe">"#).expect("the probe") + 16..];
    let probe = &probe[..probe.find("</pre>").unwrap()];
    let probe: Value = serde_json::from_str(&probe.replace("&quot;", "\"").replace("&amp;", "&")).unwrap();
    let shot = page.with_extension("png");
    let run = Command::new(program)
        .args(common)
        .arg(&window)
        .arg(format!("--screenshot={}", shot.display()))
        .arg(&url)
        .output()
        .unwrap();
    assert!(run.status.success(), "chromium --screenshot failed: {}", String::from_utf8_lossy(&run.stderr));
    let errors: Vec<String> = [&dom.stderr, &run.stderr]
        .iter()
        .flat_map(|e| String::from_utf8_lossy(e).lines().map(str::to_owned).collect::<Vec<_>>())
        .filter(|l| l.contains("CONSOLE") && (l.contains("Uncaught") || l.contains("Error")))
        .collect();
    let decoder = png::Decoder::new(std::fs::File::open(&shot).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).unwrap();
    (probe, info, pixels, errors)
}

fn pixel(info: &png::OutputInfo, pixels: &[u8], x: f64, y: f64) -> [u8; 3] {
    let channels = info.color_type.samples();
    let at = (y.round() as usize * info.width as usize + x.round() as usize) * channels;
    [pixels[at], pixels[at + 1], pixels[at + 2]]
}

fn hex(colour: &str) -> [u8; 3] {
    let v = u32::from_str_radix(colour.trim_start_matches('#'), 16).unwrap();
    [(v >> 16) as u8, (v >> 8) as u8, v as u8]
}

/// Every drawn robot's centre pixel has its colour, and the robots' pixel positions are their
/// true positions at `t` under one scale and offset per panel (to the quantization and the
/// pixel's rounding).
fn check_robots(probe: &Value, info: &png::OutputInfo, pixels: &[u8], sample: &Sample, dim: usize) {
    let projections: &[(usize, usize)] = if dim == 3 { &[(0, 1), (0, 2), (1, 2)] } else { &[(0, 1)] };
    for (panel, &(a, b)) in probe["panels"].as_array().unwrap().iter().zip(projections) {
        let _ = panel;
        let k = projections.iter().position(|&p| p == (a, b)).unwrap();
        let points = probe["points"][k].as_array().unwrap();
        for p in points {
            let (x, y) = (p[1].as_f64().unwrap(), p[2].as_f64().unwrap());
            assert_eq!(pixel(info, pixels, x, y), hex(p[3].as_str().unwrap()), "robot {} at ({x}, {y})", p[0]);
        }
        // One scale for every pair of robots, y pointing up.
        let true_at = |r: usize| (sample.q[r * dim + a], sample.q[r * dim + b]);
        let (r0, r1) = (points[0][0].as_u64().unwrap() as usize, points[1][0].as_u64().unwrap() as usize);
        let (t0, t1) = (true_at(r0), true_at(r1));
        let (p0, p1) = (
            (points[0][1].as_f64().unwrap(), points[0][2].as_f64().unwrap()),
            (points[1][1].as_f64().unwrap(), points[1][2].as_f64().unwrap()),
        );
        let scale = (p1.0 - p0.0).hypot(p1.1 - p0.1) / (t1.0 - t0.0).hypot(t1.1 - t0.1);
        for p in points {
            let r = p[0].as_u64().unwrap() as usize;
            let t = true_at(r);
            let expected = (p0.0 + (t.0 - t0.0) * scale, p0.1 - (t.1 - t0.1) * scale);
            let (x, y) = (p[1].as_f64().unwrap(), p[2].as_f64().unwrap());
            assert!(
                (x - expected.0).abs() < 0.5 && (y - expected.1).abs() < 0.5,
                "robot {r} drawn at ({x}, {y}), expected {expected:?}"
            );
        }
    }
}

#[test]
fn a_pair_inside_its_safety_distance_is_drawn_where_it_is_and_ringed_in_red() {
    let Some(program) = chromium() else { return };
    let dir = tempfile::tempdir().unwrap();
    let scenario = scenario(PASSING, "passing");
    let (run, page, _) = viewer(&scenario, dir.path());
    assert_eq!(run.metrics.collisions, Some(0), "robots 0 and 1 share no collision leaf, so are not counted");
    // The moment they are closest: 1 s in, when they pass.
    let closest = run.track.iter().min_by(|a, b| {
        let d = |s: &Sample| (s.q[0] - s.q[2]).hypot(s.q[1] - s.q[3]);
        d(a).total_cmp(&d(b))
    });
    let sample = closest.unwrap();
    let (probe, info, pixels, errors) =
        browse(&program, &page, &format!("t={}&probe=1&trails=0", sample.t), (1200, 800));
    assert!(errors.is_empty(), "console errors: {errors:?}");
    assert_eq!(probe["collisions"], serde_json::json!([[0, 1]]));
    check_robots(&probe, &info, &pixels, sample, 2);
    // A red ring (#d62728) around the pair: such pixels within 40 px of robot 0, none near robot
    // 2 (whose own colour, #e15759, is a lighter red).
    let red = |x0: f64, y0: f64| {
        (-40..=40).flat_map(|dx| (-40..=40).map(move |dy| (dx, dy))).any(|(dx, dy)| {
            let [r, g, b] = pixel(&info, &pixels, x0 + dx as f64, y0 + dy as f64);
            r > 180 && g < 60 && b < 60
        })
    };
    let at = |k: usize| (probe["points"][0][k][1].as_f64().unwrap(), probe["points"][0][k][2].as_f64().unwrap());
    assert!(red(at(0).0, at(0).1), "no red ring around robots 0 and 1");
    assert!(!red(at(2).0, at(2).1), "a red ring around robot 2, which collides with nothing");
    // The background elsewhere: the panel's inner corners are white.
    let panel = &probe["panels"][0];
    let (left, top, side) = (panel[0].as_f64().unwrap(), panel[1].as_f64().unwrap(), panel[2].as_f64().unwrap());
    for (x, y) in [(left + 4.0, top + 4.0), (left + side - 4.0, top + 4.0), (left + 4.0, top + side - 4.0)] {
        assert_eq!(pixel(&info, &pixels, x, y), [255, 255, 255], "background at ({x}, {y})");
    }
}

#[test]
fn a_three_d_run_is_drawn_in_three_projections() {
    let Some(program) = chromium() else { return };
    let dir = tempfile::tempdir().unwrap();
    let scenario = scenario(THREE_D, "three-d");
    let (run, page, _) = viewer(&scenario, dir.path());
    let sample = &run.track[run.track.len() / 2];
    let (probe, info, pixels, errors) =
        browse(&program, &page, &format!("t={}&probe=1&trails=0", sample.t), (1500, 700));
    assert!(errors.is_empty(), "console errors: {errors:?}");
    assert_eq!(probe["panels"].as_array().unwrap().len(), 3);
    check_robots(&probe, &info, &pixels, sample, 3);
}

#[test]
fn a_swarm_of_ten_thousand_fits_in_ten_megabytes_and_is_drawn() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = Scenario::find_sized("random-goals", &swarm_rmp::scenario::Size::of(Some(10_000), None)).unwrap();
    let options = RunOptions { duration: Some(0.5), ..Default::default() };
    let run = scenario.run(&options, |_| {}).unwrap();
    let outputs = RunOutputs::new(&scenario, &options, Value::Null, &run, 0.0).unwrap();
    let html = &outputs.files.iter().find(|f| f.0 == "viewer.html").unwrap().1;
    // The bound docs/command.md states.
    assert!(html.len() < 10_000_000, "the viewer of 10⁴ robots is {} bytes", html.len());
    let Some(program) = chromium() else { return };
    let page = dir.path().join("viewer.html");
    std::fs::write(&page, html).unwrap();
    let sample = run.track.last().unwrap();
    let (probe, info, pixels, errors) =
        browse(&program, &page, &format!("t={}&probe=1&trails=0&goals=1&frames=30", sample.t), (1200, 800));
    assert!(errors.is_empty(), "console errors: {errors:?}");
    let points = probe["points"][0].as_array().unwrap();
    assert_eq!(points.len(), 10_000);
    // Robots overlap at this scale: count those whose centre shows their own colour.
    let own = points
        .iter()
        .filter(|p| {
            pixel(&info, &pixels, p[1].as_f64().unwrap(), p[2].as_f64().unwrap()) == hex(p[3].as_str().unwrap())
        })
        .count();
    assert!(own > 9_000, "only {own} of 10⁴ robots show their colour at their centre");
    // Measured and reported, not asserted (the machine is shared): headless Chromium's
    // software canvas, each frame with its 1 s trail and rasterized.
    let frame_ms = probe["frame_ms"].as_f64().unwrap();
    eprintln!(
        "10⁴ robots: viewer {} bytes, first frame drawn {:.0} ms after the script started, then {frame_ms:.1} ms a frame ({:.0} frames/s)",
        html.len(),
        probe["first_frame_ms"].as_f64().unwrap(),
        1000.0 / frame_ms
    );
}
