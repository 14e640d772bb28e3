//! The figures: every built-in drawn small, smooth and legible (sub-pixel coordinates, one
//! colour per team, no "−0" tick, under 300 KB), the same whatever `--every` is, 3-D runs as
//! three projections, and the PNG rendered from the SVG at twice its size.

use swarm_rmp::scenario::{RunOptions, BUILTINS};
use swarm_rmp::{plot, Framework, Scenario};

/// The values of attribute `name` on every element `tag` of `svg`.
fn attributes<'a>(svg: &'a str, tag: &str, name: &str) -> Vec<&'a str> {
    svg.split(&format!("<{tag} "))
        .skip(1)
        .filter_map(|element| {
            let element = &element[..element.find('>').unwrap_or(element.len())];
            let start = element
                .find(&format!(" {name}=\""))
                .map(|k| k + name.len() + 3)
                .or_else(|| element.starts_with(&format!("{name}=\"")).then_some(name.len() + 2))?;
            Some(&element[start..start + element[start..].find('"')?])
        })
        .collect()
}

fn texts(svg: &str) -> Vec<&str> {
    svg.split("<text ").skip(1).map(|t| &t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()]).collect()
}

fn figure(name: &str) -> (Scenario, String) {
    let scenario = Scenario::builtin(name).unwrap();
    let run = scenario.run(&RunOptions::default(), |_| {}).unwrap();
    let framework = scenario.framework_name(scenario.run_framework(&RunOptions::default()).unwrap());
    let svg = plot::svg(&scenario, &framework, &run.track);
    (scenario, svg)
}

#[test]
fn every_builtin_is_drawn_small_smooth_and_in_team_colours() {
    for (name, _) in BUILTINS {
        let (scenario, svg) = figure(name);
        // The size bound for any built-in.
        assert!(svg.len() < 300_000, "{name}: the SVG is {} bytes", svg.len());
        if *name == "two-teams" {
            // The two leaders cycle through the same two points: each point has both colours'
            // stars, the later one nested smaller on top (the orange hid the blue).
            assert_eq!(svg.matches("<use href=\"#goal0\"").count(), 2, "{svg}");
            assert_eq!(svg.matches("<use href=\"#goal1\"").count(), 2, "{svg}");
            // Its leaders, 0 and 5 (the robots with goals in teams that follow them), are
            // named in the legend and ringed at their starts and ends: four rings and the
            // legend's (the only circles of radius 8).
            assert!(texts(&svg).contains(&"leaders (robots 0, 5), ringed"), "{svg}");
            assert_eq!(svg.matches(" r=\"8\"").count(), 5, "{svg}");
            // Formations at five instants (`t = 0, 20, 40, 60, 80 s`).
            assert!(texts(&svg).iter().any(|t| t.starts_with("t = 0, ") && t.matches(", ").count() == 4), "{svg}");
        }
        // Leaders only where a formation follows a robot with a goal: the paper's formation
        // experiments (leader 0), two-teams (0 and 5) and cyclic-pursuit's triangle (robot
        // 5); never a swap, where every robot has a goal.
        let leaders = texts(&svg).iter().find(|t| t.starts_with("leader")).map(|t| t.to_string());
        let expected = match *name {
            "formation-rmpa" | "formation-rmpb" | "robotarium-formation" => Some("leader (robot 0), ringed"),
            "two-teams" => Some("leaders (robots 0, 5), ringed"),
            "cyclic-pursuit" => Some("leader (robot 5), ringed"),
            _ => None,
        };
        assert_eq!(leaders.as_deref(), expected, "{name}");
        // Paths at sub-pixel precision: some coordinate has a fractional part.
        let paths = attributes(&svg, "polyline", "points");
        assert!(paths.iter().any(|p| p.split([' ', ',']).any(|c| c.contains('.'))), "{name}: whole pixels only");
        // Tick labels never read minus zero.
        for t in texts(&svg) {
            let bare = t.trim_start_matches(['-', '\u{2212}']);
            assert!(!(t != bare && bare.chars().all(|c| c == '0' || c == '.')), "{name}: tick label {t:?}");
        }
        // One colour per team: the trajectory strokes (width 1.6) take one colour per
        // connected component of the formation edges.
        let spec = scenario.metric_spec();
        let mut parent: Vec<usize> = (0..scenario.robots()).collect();
        fn find(p: &mut [usize], r: usize) -> usize {
            if p[r] == r {
                r
            } else {
                let t = find(p, p[r]);
                p[r] = t;
                t
            }
        }
        for &(i, j, _) in &spec.edges {
            let (a, b) = (find(&mut parent, i), find(&mut parent, j));
            parent[a] = b;
        }
        let components: std::collections::BTreeSet<usize> =
            (0..scenario.robots()).map(|r| find(&mut parent, r)).collect();
        let strokes: std::collections::BTreeSet<&str> = svg
            .lines()
            .filter(|l| l.starts_with("<polyline") && l.contains("stroke-width=\"1.6\""))
            .map(|l| attributes(l, "polyline", "stroke")[0])
            .collect();
        assert_eq!(strokes.len(), components.len().min(10), "{name}: team colours {strokes:?}");
        // A legend line per team (up to twelve).
        // (Not "robot sizes at the end", the sizes' line.)
        let team_line =
            |t: &&&str| t.strip_prefix("robot ").is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit()));
        let legend = texts(&svg).iter().filter(|t| team_line(t) || t.starts_with("formation: ")).count();
        assert_eq!(legend, components.len().min(12), "{name}");
    }
}

#[test]
fn the_plot_does_not_depend_on_every() {
    let scenario = Scenario::builtin("formation-rmpa").unwrap();
    let draw = |every| {
        let run = scenario.run(&RunOptions { every: Some(every), ..Default::default() }, |_| {}).unwrap();
        plot::svg(&scenario, "centralized", &run.track)
    };
    let (dense, sparse) = (draw(1), draw(1000));
    assert_eq!(dense, sparse);
    // And a plot rate of one state in 1,000 draws a coarser, different path.
    let run = scenario.run(&RunOptions { plot_every: Some(1000), ..Default::default() }, |_| {}).unwrap();
    assert_ne!(plot::svg(&scenario, "centralized", &run.track), dense);
}

#[test]
fn a_3d_run_is_drawn_as_three_labelled_projections() {
    let text = "framework = \"decentralized\"\ndim = 3\ndt = 0.01\nduration = 2.0\n\n\
        [[robot]]\nposition = [0.0, 0.0, 0.0]\n\n[[robot]]\nposition = [1.0, 0.0, 0.5]\n\n\
        [[collision]]\npairs = \"all\"\nsafety_distance = 0.18\nalpha = 1e-5\nepsilon = 1e-8\neta = 0.2\n\n\
        [[goal]]\nkind = \"b\"\nrobot = 0\ntarget = [1.0, 0.0, 0.5]\nmetric = 1.0\nalpha = 1.0\neta = 2.0\n\n\
        [[goal]]\nkind = \"b\"\nrobot = 1\ntarget = [0.0, 0.0, 0.0]\nmetric = 1.0\nalpha = 1.0\neta = 2.0\n";
    let scenario = Scenario::parse(text, "three.toml", "three").unwrap();
    let run = scenario.run(&RunOptions::default(), |_| {}).unwrap();
    let svg = plot::svg(&scenario, "decentralized", &run.track);
    let labels = texts(&svg);
    for projection in ["x\u{2013}y projection", "x\u{2013}z projection", "y\u{2013}z projection"] {
        assert!(labels.contains(&projection), "{labels:?}");
    }
    assert!(labels.contains(&"z (m)"));
    assert_eq!(scenario.run_framework(&RunOptions::default()).unwrap(), Framework::Decentralized);
}

#[test]
fn the_png_is_the_svg_at_twice_its_size_in_the_teams_colours() {
    let (_, svg) = figure("two-teams");
    let png = plot::png(&svg).unwrap();
    let image = resvg::tiny_skia::Pixmap::decode_png(&png.bytes).unwrap();
    let width: f64 = attributes(&svg, "svg", "width")[0].parse().unwrap();
    let height: f64 = attributes(&svg, "svg", "height")[0].parse().unwrap();
    assert_eq!((image.width() as f64, image.height() as f64), (2.0 * width, 2.0 * height));
    // Both teams' colours appear: over a thousand pixels within 40 of each in every channel
    // (paths are drawn anti-aliased at 0.85 opacity, so few pixels hold the exact colour).
    let strokes: Vec<[u8; 3]> = svg
        .lines()
        .filter(|l| l.starts_with("<polyline") && l.contains("stroke-width=\"1.6\""))
        .map(|l| attributes(l, "polyline", "stroke")[0])
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .map(|c| {
            let v = u32::from_str_radix(&c[1..], 16).unwrap();
            [(v >> 16) as u8, (v >> 8) as u8, v as u8]
        })
        .collect();
    assert_eq!(strokes.len(), 2);
    for colour in strokes {
        let near = image.pixels().iter().filter(|p| {
            let c = p.demultiply();
            [c.red(), c.green(), c.blue()].iter().zip(colour).all(|(&a, b)| (a as i32 - b as i32).abs() < 40)
        });
        assert!(near.count() > 1000, "too few pixels near {colour:?}");
    }
}

#[test]
fn a_large_swarm_is_drawn_one_robot_in_k_and_renders() {
    // 5,000 robots: one in every 3 drawn (at most 2,000), said in the legend; the SVG stays
    // renderable (every robot of 10⁵ overflowed resvg's node limit).
    let scenario = Scenario::find_sized("random-goals", &swarm_rmp::scenario::Size::of(Some(5000), None)).unwrap();
    let options = RunOptions { duration: Some(0.05), ..RunOptions::default() };
    let run = scenario.run(&options, |_| {}).unwrap();
    let svg = plot::svg(&scenario, "decentralized", &run.track);
    assert!(texts(&svg).contains(&"one robot in 3 drawn (1667 of 5000)"), "{:?}", texts(&svg));
    let paths = svg.lines().filter(|l| l.starts_with("<polyline") && l.contains("stroke-width=\"1.6\"")).count();
    assert_eq!(paths, 1667);
    assert!(plot::png(&svg).is_ok());
}

#[test]
fn circle_swap_at_its_default_size_is_drawn_within_the_bound_without_snapshots() {
    // 250 robots over the built-in's 70 s: its markers are grouped by colour, its goals one
    // shape used 250 times, and a swarm has no positions at the instants between. The bound
    // is 2.4 KB per robot: with the crowd leaves each of the 250 paths crosses the circle and
    // weaves through the middle (measured 1.8 KB each, 451 KB in all; the jammed paths of the
    // paper's leaves took under 1.2 KB).
    let scenario = Scenario::find_sized("circle-swap", &swarm_rmp::scenario::Size::default()).unwrap();
    let run = scenario.run(&RunOptions::default(), |_| {}).unwrap();
    let svg = plot::svg(&scenario, "decentralized", &run.track);
    assert!(svg.len() < 600_000, "circle-swap: the SVG is {} bytes", svg.len());
    assert_eq!(svg.matches("<use href=\"#goal0\"").count(), 250);
    assert_eq!(svg.matches("<polygon id=\"goal").count(), 1, "no two goals coincide");
    assert!(!texts(&svg).iter().any(|t| t.starts_with("t = ")), "a swarm's legend lists no instants");
    // Starts and ends: a circle per robot each, in groups of one paint.
    assert!(svg.matches("<circle ").count() >= 500);
    let painted = svg.lines().filter(|l| l.starts_with("<circle ") && l.contains("fill=")).count();
    assert!(painted < 10, "{painted} circles carry a paint of their own (only the legend's should)");
}

#[test]
fn a_swarm_of_lone_robots_is_coloured_by_start_angle_not_by_a_repeating_palette() {
    // 5,000 robots, one in 3 drawn: ten palette colours would repeat (drawing every 3rd robot
    // of a 10-colour cycle showed a few of them) and a per-robot legend would list robots not
    // drawn. Instead the drawn paths take many hues, the legend says how, and names no robot.
    let scenario = Scenario::find_sized("random-goals", &swarm_rmp::scenario::Size::of(Some(5000), None)).unwrap();
    let options = RunOptions { duration: Some(0.05), ..RunOptions::default() };
    let run = scenario.run(&options, |_| {}).unwrap();
    let svg = plot::svg(&scenario, "decentralized", &run.track);
    let strokes: std::collections::BTreeSet<&str> = svg
        .lines()
        .filter(|l| l.starts_with("<polyline") && l.contains("stroke-width=\"1.6\""))
        .flat_map(|l| attributes(l, "polyline", "stroke"))
        .collect();
    assert!(strokes.len() >= 20, "the drawn robots take only {} colours: {strokes:?}", strokes.len());
    let legend = texts(&svg);
    assert!(legend.contains(&"5000 robots in no formation, coloured"), "{legend:?}");
    assert!(!legend.iter().any(|t| t.starts_with("robot ")), "the legend names robots: {legend:?}");
    // A team of five, in one formation, keeps its team colour (the paper's figures).
    let (pentagon, svg) = figure("formation-rmpa");
    assert_eq!(pentagon.robots(), 5);
    assert!(texts(&svg).iter().any(|t| t.starts_with("formation: robots 0")));
}

#[test]
fn a_swarms_figure_shows_robots_home_closest_approach_and_mean_speed_against_time() {
    let scenario = Scenario::find_sized("random-goals", &swarm_rmp::scenario::Size::of(Some(64), None)).unwrap();
    assert!(scenario.robots() > plot::SWARM);
    let options = RunOptions { duration: Some(30.0), ..RunOptions::default() };
    let run = scenario.run(&options, |_| {}).unwrap();
    let traces = plot::swarm_traces(&scenario, &run.track);
    let names: Vec<&str> = traces.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["robots home (%)", "closest approach (m)", "mean speed (m/s)"]);
    // Against the run's own metrics: the share home at the end, the closest approach (the
    // track keeps fewer states than the metrics watch, so it is never closer), and the start at rest.
    let last = traces[0].points.last().unwrap();
    assert!((last.1 - 100.0 * run.metrics.goals_reached.unwrap()).abs() < 1e-9, "{last:?}");
    let closest = traces[1].points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let watched = run.metrics.min_pair_distance.unwrap();
    assert!(closest >= watched - 1e-12 && closest < watched + 0.05, "{closest} against {watched}");
    assert_eq!(traces[2].points[0], (0.0, 0.0));
    let svg = plot::svg(&scenario, "decentralized", &run.track);
    for name in names {
        assert!(texts(&svg).contains(&format!("{name} against t (s)").as_str()), "{name}");
    }
    // A team of a few robots has no such row.
    let (_, small) = figure("goal-swap-rmpa");
    assert!(!texts(&small).iter().any(|t| t.contains("against t")));
}

#[test]
fn the_animation_has_its_frames_in_the_runs_colours_and_stays_small() {
    let (scenario, _) = figure("two-teams");
    let options = RunOptions::default();
    let run = scenario.run(&options, |_| {}).unwrap();
    let bytes = plot::gif(&scenario, "centralized", &run.track).unwrap();
    // Frames after the first hold only what changed (1.8 MB before, 0.5 MB since).
    assert!(bytes.len() < 1_000_000, "the GIF is {} bytes", bytes.len());
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(bytes.as_slice()).unwrap();
    let (width, height) = (decoder.width(), decoder.height());
    // Each frame composited over the one before, as a viewer shows it: its rectangle's
    // opaque pixels replace those beneath, its transparent ones keep them.
    let mut screen = vec![0u8; width as usize * height as usize * 4];
    let mut frames = 0;
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!(frame.dispose, gif::DisposalMethod::Keep);
        for (k, p) in frame.buffer.chunks_exact(4).enumerate() {
            let (x, y) =
                (frame.left as usize + k % frame.width as usize, frame.top as usize + k / frame.width as usize);
            if p[3] > 0 {
                screen[(y * width as usize + x) * 4..][..4].copy_from_slice(p);
            }
        }
        if frames == 0 {
            assert_eq!((frame.width, frame.height), (width, height), "the first frame is whole");
        }
        frames += 1;
    }
    assert_eq!(frames, 80);
    // Every pixel of the last picture is opaque (the first frame covered all) ...
    assert!(screen.chunks_exact(4).all(|p| p[3] == 255));
    // ... and it shows both teams' colours (the plot's: Tableau blue and orange), each over at
    // least a few dozen pixels after the reduction to 256 colours.
    let pixels = &screen;
    if let Some(path) = std::env::var_os("SWARM_RMP_GIF_FRAME") {
        let file = std::fs::File::create(path).unwrap();
        let mut encoder = png::Encoder::new(file, width as u32, height as u32);
        encoder.set_color(png::ColorType::Rgba);
        encoder.write_header().unwrap().write_image_data(pixels).unwrap();
    }
    for colour in [[0x4e, 0x79, 0xa7], [0xf2, 0x8e, 0x2b]] {
        let near = pixels.chunks_exact(4).filter(|p| (0..3).all(|c| (p[c] as i32 - colour[c]).abs() < 24)).count();
        assert!(near > 40, "{near} pixels near {colour:?}");
    }
}

#[test]
fn the_snapshots_figure_has_a_panel_per_instant_with_every_robot_and_the_formation() {
    let scenario = Scenario::builtin("two-teams").unwrap();
    let run = scenario.run(&RunOptions::default(), |_| {}).unwrap();
    let svg = plot::snapshots_svg(&scenario, "centralized", &run.track, 5);
    // Five panels titled at 0, 20, 40, 60 and 80 s (the track's states nearest them).
    let titles: Vec<&str> = texts(&svg).into_iter().filter(|t| t.starts_with("t = ")).collect();
    assert_eq!(titles, ["t = 0 s", "t = 20 s", "t = 40 s", "t = 60 s", "t = 80 s"]);
    // In each panel every robot (9) as a dot (radius 3.4), every formation edge, the leaders
    // ringed, and the teams named once beneath.
    assert_eq!(svg.matches(" r=\"3.4\"").count(), 5 * 9, "dots");
    let edges = scenario.metric_spec().edges.len();
    assert_eq!(svg.matches("stroke-width=\"1.3\"").count(), 5 * edges, "edges");
    assert_eq!(svg.matches(" r=\"8\"").count(), 5 * 2, "leader rings");
    let legend: Vec<&str> = texts(&svg).into_iter().filter(|t| t.starts_with("formation: ")).collect();
    assert_eq!(legend, ["formation: robots 0\u{2013}4", "formation: robots 5\u{2013}8"]);
    assert!(svg.len() < 300_000, "{} bytes", svg.len());
    assert!(plot::png(&svg).is_ok());
    // Out of range: clamped to 2..=12 by the library (the command refuses them).
    let two = plot::snapshots_svg(&scenario, "centralized", &run.track, 1);
    assert_eq!(texts(&two).into_iter().filter(|t| t.starts_with("t = ")).count(), 2);
}

#[test]
fn a_legend_names_kinds_only_where_a_team_mixes_them() {
    // Unicycles facing different ways are one kind: no legend line says "(unicycle)"; a point
    // among them makes the team mixed, and each single robot's line names its kind.
    let text = Scenario::builtin_text("goal-swap-rmpa", &swarm_rmp::scenario::Size::default()).unwrap();
    // Robot k (from 1) a unicycle facing k rad, but for `point`.
    let team = |point: Option<usize>| {
        let mut robots = 0;
        let line = |l: &str| {
            robots += (l == "[[robot]]\n") as usize;
            match l == "[[robot]]\n" && Some(robots) != point {
                true => format!("[[robot]]\nkind = \"unicycle\"\nheading = {robots}.0\n"),
                false => l.to_string(),
            }
        };
        text.split_inclusive('\n').map(line).collect::<String>()
    };
    let (all, mixed) = (team(None), team(Some(2)));
    let legend = |text: &str| {
        let s = Scenario::parse(text, "t.toml", "t").unwrap();
        let run = s.run(&RunOptions { duration: Some(0.1), ..Default::default() }, |_| {}).unwrap();
        let svg = plot::svg(&s, "centralized", &run.track);
        texts(&svg).iter().filter(|t| t.starts_with("robot ")).map(|t| t.to_string()).collect::<Vec<_>>()
    };
    assert_eq!(legend(&all), ["robot 0", "robot 1", "robot 2"]);
    assert_eq!(legend(&mixed), ["robot 0 (unicycle)", "robot 1 (point)", "robot 2 (unicycle)"]);
}
