//! The README and the manual (`docs/*.md`) as a user reads them: every `swarm-rmp` command
//! line in their shell blocks parses (its subcommand and flags exist) and names built-ins that
//! exist, and the tutorial runs as written and prints what it shows. (Their Rust blocks run
//! as doctests: `src/lib.rs`.)

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn swarm_rmp(args: &[&str], dir: &Path, parse_only: bool) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_swarm-rmp"));
    command.args(args).current_dir(dir);
    if parse_only {
        command.env("SWARM_RMP_PARSE_ONLY", "1");
    }
    command.output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The README and every chapter of the manual.
fn pages() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    pages.sort();
    pages.insert(0, root.join("README.md"));
    pages
}

/// The blocks of `language` in a Markdown page, in order.
fn blocks<'a>(page: &'a str, language: &str) -> Vec<&'a str> {
    let fence = format!("```{language}\n");
    page.split(fence.as_str()).skip(1).map(|rest| rest.split("```").next().unwrap()).collect()
}

/// The `swarm-rmp` command lines of a shell block: continuations joined, comments, output
/// redirections and pipes dropped, shell variables given a value.
fn command_lines(block: &str) -> Vec<Vec<String>> {
    let joined = block.replace("\\\n", " ");
    joined
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("swarm-rmp "))
        .map(|l| {
            let l = l.split(" # ").next().unwrap();
            let l = l.split(['>', '|']).next().unwrap();
            l.split_whitespace().skip(1).map(|w| w.replace("$SLURM_ARRAY_TASK_ID", "3")).collect()
        })
        .collect()
}

#[test]
fn every_documented_command_line_parses_and_names_real_builtins() {
    let dir = tempfile::tempdir().unwrap();
    let list = swarm_rmp(&["list"], dir.path(), false);
    let builtins = String::from_utf8_lossy(&list.stdout).into_owned();
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        for block in blocks(&text, "sh") {
            for line in command_lines(block) {
                let args: Vec<&str> = line.iter().map(String::as_str).collect();
                let o = swarm_rmp(&args, dir.path(), true);
                assert!(o.status.success(), "{}: swarm-rmp {}: {}", page.display(), line.join(" "), stderr(&o));
                // The scenario a command names is a file of the page's own, or a built-in.
                let takes_scenario = ["run", "show", "accel", "montecarlo"].contains(&args[0]);
                if let (true, Some(name)) = (takes_scenario, args.get(1)) {
                    let listed = builtins.lines().any(|l| l.split_whitespace().next() == Some(name));
                    assert!(listed || name.ends_with(".toml"), "{}: no built-in `{name}`", page.display());
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 40, "only {checked} command lines found");
    // And the check can fail: a flag that does not exist is refused.
    let o = swarm_rmp(&["run", "two-teams", "--no-such-flag"], dir.path(), true);
    assert!(!o.status.success());
}

#[test]
fn the_tutorial_runs_as_written_and_prints_what_it_shows() {
    let dir = tempfile::tempdir().unwrap();
    let page = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/tutorial.md")).unwrap();
    let (shell, toml, text) = (blocks(&page, "sh"), blocks(&page, "toml"), blocks(&page, "text"));
    let mut said = String::new();
    for block in shell {
        for line in command_lines(block) {
            let args: Vec<&str> = line.iter().map(String::as_str).collect();
            let o = swarm_rmp(&args, dir.path(), false);
            assert!(o.status.success(), "swarm-rmp {}: {}", line.join(" "), stderr(&o));
            said += &stderr(&o);
            if args.starts_with(&["show", "goal-swap-decentralized"]) {
                // `> my.toml`, then part 2's obstacle before the first [[goal]].
                let file = String::from_utf8(o.stdout).unwrap();
                let at = file.find("[[goal]]").unwrap();
                let edited = format!("{}{}\n{}", &file[..at], toml[0], &file[at..]);
                std::fs::write(dir.path().join("my.toml"), edited).unwrap();
            }
        }
    }
    // Every output the tutorial shows is what the commands printed.
    for shown in text {
        let first = shown.lines().next().unwrap();
        if first.starts_with("1 of 3") || first.starts_with("3 of 3") || first.contains("rollouts:") {
            assert!(said.contains(first), "the tutorial shows `{first}`; the commands said:\n{said}");
        }
    }
    let merged = std::fs::read(dir.path().join("runs/merged/rollouts.csv")).unwrap();
    assert_eq!(merged, std::fs::read(dir.path().join("runs/my-study/rollouts.csv")).unwrap());
    assert!(
        dir.path().join("runs/my/trajectory.npz").is_file() && dir.path().join("runs/my-study/study.html").is_file()
    );
}

#[test]
fn the_readme_scenario_file_runs_and_its_robots_swap() {
    let dir = tempfile::tempdir().unwrap();
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let file = blocks(&readme, "toml")[0];
    std::fs::write(dir.path().join("two.toml"), file).unwrap();
    let o = swarm_rmp(&["run", "two.toml", "--out", "runs/two"], dir.path(), false);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 of 2 robots home (100.0 %)") && stderr(&o).contains("no collision"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_readme_opens_with_animations_that_exist_and_stay_small() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let opening: String = readme.lines().take(16).collect::<Vec<_>>().join("\n");
    for gif in ["docs/formation-rmpa.gif", "docs/circle-swap.gif"] {
        assert!(opening.contains(&format!("]({gif})")), "the README does not open with {gif}");
        let bytes = std::fs::read(root.join(gif)).unwrap();
        assert!(bytes.starts_with(b"GIF89a"), "{gif} is not a GIF");
        // Small enough to sit in the repository and load with the page.
        assert!(bytes.len() < 1_000_000, "{gif} is {} bytes", bytes.len());
    }
}
