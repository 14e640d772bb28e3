//! The library's parameters as each front end names them. A library message names a
//! parameter as `⟨name⟩` and suggests a value as `⟨name=value⟩` (snake-case names: `backend`,
//! `robots`, `dt`, …), never a flag or a keyword argument; each front end renders them in its
//! own language ([`render`]): the command as flags (`--backend cpu`), Python as keyword
//! arguments (`backend="cpu"`), plain text as words (`backend cpu`).

/// Who a message is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frontend {
    /// Words: rows of a study, pages.
    Plain,
    /// The `swarm-rmp` command: flags.
    Command,
    /// The Python package: keyword arguments.
    Python,
}

/// `⟨name⟩`: parameter `name` in a library message.
pub fn param(name: &str) -> String {
    format!("\u{27e8}{name}\u{27e9}")
}

/// `⟨name=value⟩`: a suggested value of parameter `name` in a library message.
pub fn suggest(name: &str, value: impl std::fmt::Display) -> String {
    format!("\u{27e8}{name}={value}\u{27e9}")
}

/// `text` with its parameters and suggestions written for `to`.
pub fn render(text: &str, to: Frontend) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(open) = rest.find('\u{27e8}') {
        let Some(len) = rest[open..].find('\u{27e9}') else { break };
        out.push_str(&rest[..open]);
        let inner = &rest[open + '\u{27e8}'.len_utf8()..open + len];
        let (name, value) = match inner.split_once('=') {
            Some((n, v)) => (n, Some(v)),
            None => (inner, None),
        };
        out.push_str(&match (to, value) {
            (Frontend::Command, None) => format!("--{}", name.replace('_', "-")),
            (Frontend::Command, Some(v)) => format!("--{} {v}", name.replace('_', "-")),
            (Frontend::Python, None) => name.to_string(),
            (Frontend::Python, Some(v)) if v.parse::<f64>().is_ok() => format!("{name}={v}"),
            (Frontend::Python, Some(v)) => format!("{name}=\"{v}\""),
            (Frontend::Plain, None) => name.replace('_', " "),
            (Frontend::Plain, Some(v)) => format!("{} {v}", name.replace('_', " ")),
        });
        rest = &rest[open + len + '\u{27e9}'.len_utf8()..];
    }
    out.push_str(rest);
    out
}

impl crate::Error {
    /// The error's message written for `to` ([`render`]).
    pub fn render(&self, to: Frontend) -> String {
        render(&self.to_string(), to)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_front_end_names_parameters_its_own_way() {
        let text = format!(
            "invalid {}: use {} or {}, or {}",
            param("plot_every"),
            suggest("backend", "cpu"),
            suggest("dt", 0.005),
            param("x")
        );
        assert_eq!(render(&text, Frontend::Command), "invalid --plot-every: use --backend cpu or --dt 0.005, or --x");
        assert_eq!(render(&text, Frontend::Python), "invalid plot_every: use backend=\"cpu\" or dt=0.005, or x");
        assert_eq!(render(&text, Frontend::Plain), "invalid plot every: use backend cpu or dt 0.005, or x");
        assert_eq!(render("no parameters ⟨ here", Frontend::Command), "no parameters ⟨ here");
    }
}
