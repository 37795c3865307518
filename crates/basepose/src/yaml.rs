//! YAML documents (map_server map files, scene files) read without expansion bombs.
//!
//! A YAML alias (`*name`) repeats the node its anchor names, so nine nested lines of
//! `&a [*a, *a, ...]` expand to billions of nodes: the DOM loader would allocate until the process
//! aborts. No file basepose reads needs an anchor or an alias, so [`load`] refuses both, and
//! nesting deeper than [`MAX_YAML_DEPTH`] (whose DOM would be dropped recursively), before any DOM
//! is built.

use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser};
use yaml_rust2::scanner::Marker;
use yaml_rust2::{Yaml, YamlLoader};

/// The deepest nesting of sequences and mappings accepted.
pub const MAX_YAML_DEPTH: usize = 64;

/// The documents of `text`, or what is wrong with it (a parser message, an anchor or alias, too
/// deep a nesting), naming the line.
pub(crate) fn load(text: &str) -> Result<Vec<Yaml>, String> {
    let mut check = Check::default();
    let parsed = Parser::new_from_str(text).load(&mut check, true);
    // The first problem in the text wins, whether the parser or the check found it.
    if let Some(message) = check.problem {
        return Err(message);
    }
    parsed.map_err(|e| e.to_string())?;
    YamlLoader::load_from_str(text).map_err(|e| e.to_string())
}

/// Watches the event stream for anchors, aliases and excessive nesting.
#[derive(Default)]
struct Check {
    depth: usize,
    problem: Option<String>,
}

impl MarkedEventReceiver for Check {
    fn on_event(&mut self, event: Event, mark: Marker) {
        if self.problem.is_some() {
            return;
        }
        let anchored = match event {
            Event::Alias(_) => true,
            Event::Scalar(_, _, anchor, _) => anchor != 0,
            Event::SequenceStart(anchor, _) | Event::MappingStart(anchor, _) => {
                self.depth += 1;
                if self.depth > MAX_YAML_DEPTH {
                    self.problem = Some(format!(
                        "line {}: sequences and mappings nest more than {MAX_YAML_DEPTH} levels deep",
                        mark.line()
                    ));
                }
                anchor != 0
            }
            Event::SequenceEnd | Event::MappingEnd => {
                self.depth = self.depth.saturating_sub(1);
                false
            }
            _ => false,
        };
        if anchored && self.problem.is_none() {
            self.problem = Some(format!(
                "line {}: YAML anchors and aliases (&name, *name) are not accepted (a file basepose reads has none, and they can expand without bound)",
                mark.line()
            ));
        }
    }
}

/// A YAML value as the user wrote it, for error messages.
pub(crate) fn describe(value: &Yaml) -> String {
    match value {
        Yaml::Real(s) | Yaml::String(s) => format!("{s:?}"),
        Yaml::Integer(i) => i.to_string(),
        Yaml::Boolean(b) => b.to_string(),
        Yaml::Array(items) => format!("[{}]", items.iter().map(describe).collect::<Vec<_>>().join(", ")),
        Yaml::Hash(_) => "a mapping".to_string(),
        Yaml::Null => "null".to_string(),
        _ => "an unsupported value".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_documents_load() {
        let docs = load("image: map.pgm\norigin: [0, 0.5, 0]\n").unwrap();
        assert_eq!(docs[0]["image"].as_str(), Some("map.pgm"));
        assert_eq!(docs[0]["origin"][1].as_f64(), Some(0.5));
    }

    #[test]
    fn an_alias_bomb_is_refused_without_expanding_it() {
        let mut text = String::from("a0: &a0 [x, x, x, x, x, x, x, x, x]\n");
        for i in 1..10 {
            let previous = format!("*a{}", i - 1);
            let items = [previous.as_str(); 9].join(", ");
            text.push_str(&format!("a{i}: &a{i} [{items}]\n"));
        }
        let err = load(&text).unwrap_err();
        assert!(err.contains("anchors and aliases"), "{err}");
        assert!(err.contains("line 1"), "{err}"); // the first anchor
        let alias_only = "a: [1]\nb: *a\n";
        assert!(load(alias_only).unwrap_err().contains("line 2"));
    }

    #[test]
    fn deep_nesting_is_refused() {
        // Flow style: yaml-rust2's scanner has a recursion limit of its own.
        let deep = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
        let err = load(&deep).unwrap_err();
        assert!(
            err.contains("nest more than 64") || err.contains("recursion limit"),
            "{err}"
        );
        // Block style.
        let block: String = (0..100).map(|i| format!("{}k{i}:\n", " ".repeat(i))).collect();
        let err = load(&block).unwrap_err();
        assert!(err.contains("nest more than 64"), "{err}");
        let fine = format!("{}{}", "[".repeat(64), "]".repeat(64));
        assert!(load(&fine).is_ok());
    }
}
