//! The crate's layers (see the crate docs' "Layers"): every `crate::` path in the code of a
//! top-level module names a module of its own layer's component or of a layer below.

use std::collections::{BTreeSet, HashMap};
use std::fs;
use std::path::{Path, PathBuf};

/// Each top-level module's layer, lowest first. Modules of one layer and one component may use
/// each other; a module may use those of lower layers only.
const LAYERS: &[(&str, &[&str])] = &[
    (
        "files",
        &[
            "error",
            "check",
            "file",
            "xml",
            "yaml",
            "frame",
            "interrupt",
            "names",
        ],
    ),
    ("geometry", &["geometry"]),
    ("urdf", &["urdf"]),
    (
        "robot",
        &["robot", "kinematics", "collision", "builder", "export"],
    ),
    ("map", &["map"]),
    ("scene", &["scene"]),
    ("task", &["task"]),
    ("solver", &["solver"]),
    ("choice", &["choice", "baselines"]),
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|(_, modules)| modules.contains(&module))
}

fn source_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).expect("the source folder") {
        let path = entry.expect("an entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a source file belongs to (`None` for lib.rs).
fn module_of(path: &Path) -> Option<String> {
    let relative = path.strip_prefix(source_dir()).expect("under src");
    let first = relative.components().next()?.as_os_str().to_str()?.to_string();
    match first.strip_suffix(".rs") {
        Some("lib") => None,
        Some(name) => Some(name.to_string()),
        None => Some(first),
    }
}

/// The code of a file without its comments (line comments, doc comments and their doctests).
fn code(text: &str) -> String {
    text.lines()
        .map(|line| match line.find("//") {
            Some(at) => &line[..at],
            None => line,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The names lib.rs re-exports at the crate root, with the top-level module each comes from.
fn root_exports() -> HashMap<String, String> {
    let lib = code(&fs::read_to_string(source_dir().join("lib.rs")).expect("lib.rs"));
    let mut exports = HashMap::new();
    for statement in lib.split(';') {
        let Some(rest) = statement.trim().strip_prefix("pub use ") else {
            continue;
        };
        let module = rest.split("::").next().unwrap_or("").trim().to_string();
        let names = match (rest.find('{'), rest.rfind('}')) {
            (Some(open), Some(close)) => rest[open + 1..close].to_string(),
            _ => rest.rsplit("::").next().unwrap_or("").to_string(),
        };
        for name in names.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            exports.insert(name.to_string(), module.clone());
        }
    }
    exports
}

/// Every `crate::<name>` in `code`, as the top-level module it resolves to.
fn uses(code: &str, exports: &HashMap<String, String>) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let mut rest = code;
    while let Some(at) = rest.find("crate::") {
        let before = rest[..at].chars().last();
        rest = &rest[at + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // `basepose_crate::`, not a path of this crate
        }
        // `crate::{a, b::c}` names several paths at once.
        let names: Vec<String> = match rest.strip_prefix('{') {
            Some(group) => group[..group.find('}').unwrap_or(group.len())]
                .split(',')
                .map(|path| path.trim().split("::").next().unwrap_or("").to_string())
                .filter(|name| !name.is_empty())
                .collect(),
            None => vec![rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect()],
        };
        for name in names {
            found.insert(exports.get(&name).cloned().unwrap_or(name));
        }
    }
    found
}

#[test]
fn every_module_uses_only_its_layer_and_those_below() {
    let exports = root_exports();
    let mut files = Vec::new();
    rust_files(&source_dir(), &mut files);
    files.sort();
    let mut problems = Vec::new();
    let mut seen = BTreeSet::new();
    for path in &files {
        let Some(module) = module_of(path) else {
            continue;
        };
        seen.insert(module.clone());
        let Some(layer) = layer_of(&module) else {
            problems.push(format!("{}: module {module} is in no layer", path.display()));
            continue;
        };
        let text = fs::read_to_string(path).expect("a source file");
        for used in uses(&code(&text), &exports) {
            match layer_of(&used) {
                None => problems.push(format!("{}: crate::{used} is in no layer", path.display())),
                Some(other) if other > layer => problems.push(format!(
                    "{}: {module} ({}) uses {used} ({}), a layer above",
                    path.display(),
                    LAYERS[layer].0,
                    LAYERS[other].0
                )),
                Some(_) => {}
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // Every listed module exists, so the table cannot silently go stale.
    for (_, modules) in LAYERS {
        for module in *modules {
            assert!(seen.contains(*module), "{module} is listed but has no source");
        }
    }
}

#[test]
fn the_check_sees_an_upward_path() {
    let exports = root_exports();
    let found = uses("use crate::solver::Interrupt; let r: crate::Robot;", &exports);
    assert!(found.contains("solver") && found.contains("robot"), "{found:?}");
    let grouped = uses("use crate::{scene::Scene, Task};", &exports);
    assert!(
        grouped.contains("scene") && grouped.contains("task"),
        "{grouped:?}"
    );
    assert!(layer_of("solver") > layer_of("geometry"));
    assert_eq!(code("let a = 1; // crate::solver"), "let a = 1; ");
}
