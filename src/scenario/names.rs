//! "Did you mean": the nearest of a set of valid names to a misspelled one, for built-ins and
//! for the keys and kinds a scenario file's parser rejects.

/// Levenshtein distance between two names.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut previous = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitution = previous + usize::from(ca != cb);
            previous = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(previous + 1);
        }
    }
    row[b.len()]
}

/// The valid name nearest to `given`, when it is close enough to be a slip: at most 3 edits
/// (ignoring case), and fewer edits than `given` has characters (so that `x` does not
/// "mean" `dt`). Ties go to the first.
pub(super) fn nearest<'a>(given: &str, valid: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let lower = given.to_lowercase();
    let distance = |n: &str| edit_distance(&n.to_lowercase(), &lower);
    let best = valid.into_iter().min_by_key(|n| distance(n))?;
    let d = distance(best);
    (d <= 3 && d < given.chars().count()).then_some(best)
}

/// The names between backticks in `text`, in order.
fn quoted(text: &str) -> Vec<&str> {
    text.split('`').skip(1).step_by(2).collect()
}

/// For a parser's message about an unknown key or kind ("unknown field `safety_distanse`,
/// expected one of `pairs`, `safety_distance`, …", or "unknown variant `aa`, expected `a` or
/// `b`"), the sentence that suggests the nearest valid one; `None` for any other message or
/// when no valid name is close.
pub(super) fn suggestion(message: &str) -> Option<String> {
    let line = message.lines().find(|l| l.starts_with("unknown field `") || l.starts_with("unknown variant `"))?;
    let (given, expected) = line.split_once(", expected ")?;
    let given = *quoted(given).first()?;
    nearest(given, quoted(expected)).map(|n| format!("did you mean `{n}`?"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slips_find_their_name_and_strangers_find_none() {
        let keys = ["pairs", "safety_distance", "alpha", "epsilon", "eta", "cutoff", "taper"];
        assert_eq!(nearest("safety_distanse", keys), Some("safety_distance"));
        assert_eq!(nearest("Alpha", keys), Some("alpha"));
        assert_eq!(nearest("epsilom", keys), Some("epsilon"));
        assert_eq!(nearest("colour", keys), None);
        // A one-letter key is never a slip for a two-letter one.
        assert_eq!(nearest("x", ["dt", "dim"]), None);
    }

    #[test]
    fn parser_messages_for_keys_and_kinds_get_a_suggestion() {
        let field = "TOML parse error at line 19, column 1\n   |\n19 | safety_distanse = 0.18\n   | ^^^^^^^^^^^^^^^\nunknown field `safety_distanse`, expected one of `pairs`, `safety_distance`, `alpha`";
        assert_eq!(suggestion(field).as_deref(), Some("did you mean `safety_distance`?"));
        let variant = "unknown variant `decentralised`, expected `centralized` or `decentralized`";
        assert_eq!(suggestion(variant).as_deref(), Some("did you mean `decentralized`?"));
        assert_eq!(suggestion("unknown variant `zzzz`, expected `a` or `b`"), None);
        assert_eq!(suggestion("invalid type: string \"a\", expected f64"), None);
    }
}
