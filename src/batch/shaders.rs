//! The WGSL files of `shaders/`, by name, and how a stage's source is put together: a file
//! names the files it uses in `#import NAME` lines (after its opening comment), and
//! [`assemble`] includes each file once, after the files it imports, without those lines. So a
//! stage lists only its own entry file, never its dependencies' dependencies.

/// Every file of `shaders/` by its name without `.wgsl`.
const FILES: [(&str, &str); 32] = [
    ("cg", include_str!("../../shaders/cg.wgsl")),
    ("cg_refine", include_str!("../../shaders/cg_refine.wgsl")),
    ("cg_solve", include_str!("../../shaders/cg_solve.wgsl")),
    ("common", include_str!("../../shaders/common.wgsl")),
    ("drive", include_str!("../../shaders/drive.wgsl")),
    ("evaluate", include_str!("../../shaders/evaluate.wgsl")),
    ("headed", include_str!("../../shaders/headed.wgsl")),
    ("held", include_str!("../../shaders/held.wgsl")),
    ("integrate", include_str!("../../shaders/integrate.wgsl")),
    ("metrics", include_str!("../../shaders/metrics.wgsl")),
    ("mulhilo", include_str!("../../shaders/mulhilo.wgsl")),
    ("neighbour_lists", include_str!("../../shaders/neighbour_lists.wgsl")),
    ("neighbour_pairs", include_str!("../../shaders/neighbour_pairs.wgsl")),
    ("neighbour_term", include_str!("../../shaders/neighbour_term.wgsl")),
    ("neighbours", include_str!("../../shaders/neighbours.wgsl")),
    ("no_neighbour_lists", include_str!("../../shaders/no_neighbour_lists.wgsl")),
    ("pair", include_str!("../../shaders/pair.wgsl")),
    ("pair_leaf", include_str!("../../shaders/pair_leaf.wgsl")),
    ("philox", include_str!("../../shaders/philox.wgsl")),
    ("real_f32", include_str!("../../shaders/real_f32.wgsl")),
    ("real_f64", include_str!("../../shaders/real_f64.wgsl")),
    ("reduce", include_str!("../../shaders/reduce.wgsl")),
    ("resolve", include_str!("../../shaders/resolve.wgsl")),
    ("rk4", include_str!("../../shaders/rk4.wgsl")),
    ("rmp", include_str!("../../shaders/rmp.wgsl")),
    ("robot_state", include_str!("../../shaders/robot_state.wgsl")),
    ("sensed", include_str!("../../shaders/sensed.wgsl")),
    ("step_state", include_str!("../../shaders/step_state.wgsl")),
    ("unary", include_str!("../../shaders/unary.wgsl")),
    ("unary_term", include_str!("../../shaders/unary_term.wgsl")),
    ("wide_ds", include_str!("../../shaders/wide_ds.wgsl")),
    ("wide_f64", include_str!("../../shaders/wide_f64.wgsl")),
];

/// The text of file `name` (`shaders/NAME.wgsl`), as written.
pub fn file(name: &str) -> &'static str {
    FILES.iter().find(|(n, _)| *n == name).map(|(_, text)| *text).unwrap_or_else(|| panic!("no shaders/{name}.wgsl"))
}

/// The files that `roots` import, directly or not, each before the files that import it, then
/// the roots, each file once and without its `#import` lines.
pub fn assemble(roots: &[&str]) -> String {
    assemble_with(roots, &[])
}

/// [`assemble`], with each file `(named, instead)` of `stand_ins` included in the place of
/// the file `named` wherever it is imported (a pipeline without what it reads).
pub fn assemble_with(roots: &[&str], stand_ins: &[(&str, &str)]) -> String {
    fn visit<'a>(name: &'a str, stand_ins: &[(&str, &'a str)], done: &mut Vec<&'a str>, out: &mut String) {
        let name = stand_ins.iter().find(|(named, _)| *named == name).map_or(name, |&(_, instead)| instead);
        if done.contains(&name) {
            return;
        }
        done.push(name);
        let text = file(name);
        for used in text.lines().filter_map(|l| l.strip_prefix("#import ")) {
            visit(used.trim(), stand_ins, done, out);
        }
        for line in text.lines().filter(|l| !l.starts_with("#import ")) {
            out.push_str(line);
            out.push('\n');
        }
    }
    let (mut done, mut out) = (Vec::new(), String::new());
    roots.iter().for_each(|root| visit(root, stand_ins, &mut done, &mut out));
    out
}

/// A complete module: its scalar's `prelude` (`real_f32.wgsl` or `real_f64.wgsl`, the GPU
/// scalar's `PRELUDE`), the shared definitions (`common.wgsl`), then [`assemble_with`]'s files
/// of `roots` with `stand_ins`.
pub fn complete(prelude: &str, roots: &[&str], stand_ins: &[(&str, &str)]) -> String {
    format!("{prelude}\n{}\n{}", file("common"), assemble_with(roots, stand_ins))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_comes_once_after_what_it_imports() {
        let reduce = assemble(&["reduce"]);
        assert!(!reduce.contains("#import"));
        let at = |name: &str| reduce.find(file(name).lines().next().unwrap()).unwrap();
        // reduce → unary_term → (pair, unary); sensed → philox → mulhilo.
        for (before, after) in
            [("pair", "unary_term"), ("unary", "unary_term"), ("mulhilo", "philox"), ("philox", "sensed")]
        {
            assert!(at(before) < at(after), "{before} after {after}");
        }
        assert!(at("unary_term") < at("reduce"));
        let pair_opening = file("pair").lines().next().unwrap();
        assert_eq!(reduce.matches(pair_opening).count(), 1, "pair.wgsl is imported thrice and included once");
    }

    #[test]
    fn a_stand_in_takes_its_files_place() {
        let lists = file("neighbour_lists").lines().next().unwrap();
        let none = file("no_neighbour_lists").lines().next().unwrap();
        let with = assemble(&["reduce"]);
        let without = assemble_with(&["reduce"], &[("neighbour_lists", "no_neighbour_lists")]);
        assert!(with.contains(lists) && !with.contains(none));
        assert!(without.contains(none) && !without.contains(lists));
        assert!(!without.contains("lists[") && !without.contains("list_starts["));
    }
}
