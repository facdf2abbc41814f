//! The core's modules stack: the top-level modules of `src/` point only down
//! [`LAYERS`], and the module graph — every file a module, down to the files inside a
//! folder — has no circle.
//!
//! The sources are read as text. A reference is a path a file names:
//! - `crate::a::b::…` (in `use` lines and in code, `{…}` groups expanded, across lines),
//! - `super::…` (resolved from the file's module: `super` of `world/neighbors/grid.rs`
//!   is `world::neighbors`),
//! - `self::…` and a path that starts with one of the file's child modules (`use
//!   grid::Grid;` in `world/neighbors.rs`, `pub use step::FilterParams;` in a `mod.rs`).
//!
//! Each names the longest prefix that is a module (`crate::world::neighbors::Neighbor`
//! names `world::neighbors`); `mod x;` declarations are not references (a parent declares
//! its children).
//!
//! The layer order reads every reference, the intra-doc links of doc comments and the
//! unit tests included (rustdoc resolves the links and a reader follows them): a
//! reference from a module to a top-level module of its own layer or above is an
//! upward edge. The circle check reads the code only (doc comments and `#[cfg(test)]`
//! modules left out: a doc link is a pointer for the reader, a unit test a user of its
//! module, neither a dependency of the library).
//!
//! `lib.rs` only declares and re-exports; it is neither checked nor a module here.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Lowest first. A module may refer only to the modules of the layers before its own;
/// modules of one layer do not refer to each other (control steers by
/// `world::separation`, not by the metrics).
const LAYERS: &[&[&str]] = &[
    &["math"],
    &["error", "parallel"],
    &["cancel", "limits", "matrix", "world", "optimizers"],
    &["safety"],
    &["filter"],
    &["control", "metrics"],
    &["scenario"],
    &["simulation"],
];

/// Circles in files of other concepts' owners, known and listed, that this check
/// tolerates until they are removed; an entry that no longer forms a circle fails the
/// check, so that the list only shrinks.
const KNOWN_CIRCLES: &[&[&str]] = &[];

/// One source file: its module path (`world::neighbors`) and text.
struct Source {
    module: String,
    text: String,
}

fn sources() -> Vec<Source> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    collect(&root, &mut files);
    files.sort();
    files
        .into_iter()
        .filter_map(|path| {
            let module = module_of(&root, &path)?;
            let text = std::fs::read_to_string(&path).expect("a readable source");
            Some(Source { module, text })
        })
        .collect()
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src/ is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            collect(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// `world/neighbors/grid.rs` → `world::neighbors::grid`; `filter/mod.rs` → `filter`;
/// `lib.rs` → none.
fn module_of(root: &Path, path: &Path) -> Option<String> {
    let relative = path.strip_prefix(root).ok()?.with_extension("");
    let mut parts: Vec<String> =
        relative.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    (parts != ["lib"]).then(|| parts.join("::"))
}

fn top(module: &str) -> &str {
    module.split("::").next().unwrap_or(module)
}

fn parent(module: &str) -> &str {
    module.rsplit_once("::").map_or("", |(p, _)| p)
}

/// The code of a file: doc and line comments blanked, `#[cfg(test)]` modules cut.
fn code_only(text: &str) -> String {
    let mut out = String::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("#[cfg(test)]")
            && lines.peek().is_some_and(|next| next.trim_start().starts_with("mod "))
        {
            // The test module runs to the end of the file (the convention here), or is
            // a file of its own (`mod tests;`, skipped with its file).
            if lines.peek().is_some_and(|next| next.trim_end().ends_with(';')) {
                lines.next();
                continue;
            }
            break;
        }
        let code = match trimmed.find("//") {
            Some(0) => "",
            _ => line.split(" //").next().unwrap_or(line),
        };
        out.push_str(code);
        out.push('\n');
    }
    out
}

fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The paths of a `use`-tree starting at `text` (after a `prefix::`): `a::b`,
/// `a::{b, c::d}`, `a::{self, *}`, `a as b`; each path is appended to `prefix`, and
/// the number of characters read is returned.
fn use_tree(text: &str, prefix: &[String], out: &mut Vec<Vec<String>>) -> usize {
    let bytes: Vec<char> = text.chars().collect();
    let mut i = 0;
    let mut path = prefix.to_vec();
    loop {
        while i < bytes.len() && bytes[i].is_whitespace() {
            i += 1;
        }
        if i < bytes.len() && bytes[i] == '{' {
            i += 1;
            loop {
                while i < bytes.len() && (bytes[i].is_whitespace() || bytes[i] == ',') {
                    i += 1;
                }
                if i >= bytes.len() || bytes[i] == '}' {
                    return i + 1;
                }
                let rest: String = bytes[i..].iter().collect();
                i += use_tree(&rest, &path, out);
            }
        }
        let start = i;
        while i < bytes.len() && is_ident_char(bytes[i]) {
            i += 1;
        }
        if i > start {
            let ident: String = bytes[start..i].iter().collect();
            if ident != "self" {
                path.push(ident);
            }
        }
        if i + 1 < bytes.len() && bytes[i] == ':' && bytes[i + 1] == ':' {
            i += 2;
            continue;
        }
        out.push(path);
        // `x as y`: the alias names nothing.
        let mut j = i;
        while j < bytes.len() && bytes[j].is_whitespace() {
            j += 1;
        }
        if bytes[j..].starts_with(&['a', 's']) && bytes.get(j + 2).is_some_and(|c| c.is_whitespace()) {
            j += 2;
            while j < bytes.len() && bytes[j].is_whitespace() {
                j += 1;
            }
            while j < bytes.len() && is_ident_char(bytes[j]) {
                j += 1;
            }
            i = j;
        }
        return i.max(1);
    }
}

/// Every module `text` (a file of module `module`) refers to, by the rules of the
/// module docs, with the names of all modules.
fn references(module: &str, text: &str, modules: &BTreeSet<String>) -> BTreeSet<String> {
    let resolve = |path: &[String]| -> Option<String> {
        (1..=path.len()).rev().map(|k| path[..k].join("::")).find(|m| modules.contains(m))
    };
    let mut found = BTreeSet::new();
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    for (k, &(at, c)) in chars.iter().enumerate() {
        let boundary = k == 0 || !is_ident_char(chars[k - 1].1) && chars[k - 1].1 != ':';
        if !boundary || !is_ident_char(c) {
            continue;
        }
        let rest = &text[at..];
        let word: String = rest.chars().take_while(|&c| is_ident_char(c)).collect();
        let after = &rest[word.len()..];
        if !after.starts_with("::") {
            continue;
        }
        let base: Vec<String> = match word.as_str() {
            "crate" => Vec::new(),
            "super" => {
                // `super::super::x`: climb once per `super`.
                let mut base = parent(module).to_string();
                let mut tail = &after[2..];
                while let Some(next) = tail.strip_prefix("super::") {
                    base = parent(&base).to_string();
                    tail = next;
                }
                let mut paths = Vec::new();
                let prefix: Vec<String> =
                    base.split("::").filter(|s| !s.is_empty()).map(str::to_string).collect();
                use_tree(tail, &prefix, &mut paths);
                found.extend(paths.iter().filter_map(|p| resolve(p)));
                continue;
            }
            "self" => module.split("::").map(str::to_string).collect(),
            child if modules.contains(&format!("{module}::{child}")) => {
                let mut base: Vec<String> = module.split("::").map(str::to_string).collect();
                base.push(child.to_string());
                base
            }
            _ => continue,
        };
        let mut paths = Vec::new();
        use_tree(&after[2..], &base, &mut paths);
        found.extend(paths.iter().filter_map(|p| resolve(p)));
    }
    found.remove(module);
    found
}

fn rank_of() -> BTreeMap<&'static str, usize> {
    LAYERS.iter().enumerate().flat_map(|(rank, layer)| layer.iter().map(move |m| (*m, rank))).collect()
}

/// Every reference from a module to a top-level module of its own layer or above, as
/// `module -> target`, and every top-level module without a layer.
fn upward_edges(sources: &[Source]) -> Vec<String> {
    let modules: BTreeSet<String> = sources.iter().map(|s| s.module.clone()).collect();
    let rank = rank_of();
    let mut problems = Vec::new();
    for source in sources {
        let own = top(&source.module);
        let Some(&own_rank) = rank.get(own) else {
            problems.push(format!("{}: module {own:?} has no layer", source.module));
            continue;
        };
        for target in references(&source.module, &source.text, &modules) {
            let to = top(&target);
            match rank.get(to) {
                _ if to == own => {}
                None => problems.push(format!("{}: unknown module crate::{to}", source.module)),
                Some(&r) if r >= own_rank => problems.push(format!("{} -> {target}", source.module)),
                Some(_) => {}
            }
        }
    }
    problems
}

/// The strongly connected components of more than one module of the code-only graph
/// (Tarjan), each sorted.
fn circles(sources: &[Source]) -> Vec<Vec<String>> {
    let modules: BTreeSet<String> = sources.iter().map(|s| s.module.clone()).collect();
    let graph: BTreeMap<String, BTreeSet<String>> = sources
        .iter()
        .filter(|s| !s.module.ends_with("::tests"))
        .map(|s| (s.module.clone(), references(&s.module, &code_only(&s.text), &modules)))
        .collect();
    struct Tarjan<'g> {
        graph: &'g BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'g str, (usize, usize)>,
        stack: Vec<&'g str>,
        found: Vec<Vec<String>>,
    }
    impl<'g> Tarjan<'g> {
        fn visit(&mut self, v: &'g str) {
            let k = self.index.len();
            self.index.insert(v, (k, k));
            self.stack.push(v);
            for w in self.graph.get(v).into_iter().flatten() {
                let w = w.as_str();
                if !self.graph.contains_key(w) {
                    continue;
                }
                match self.index.get(w) {
                    None => {
                        self.visit(w);
                        let low = self.index[w].1.min(self.index[v].1);
                        self.index.get_mut(v).expect("visited").1 = low;
                    }
                    Some(&(w_index, _)) if self.stack.contains(&w) => {
                        let low = w_index.min(self.index[v].1);
                        self.index.get_mut(v).expect("visited").1 = low;
                    }
                    Some(_) => {}
                }
            }
            let (v_index, v_low) = self.index[v];
            if v_index == v_low {
                let at = self.stack.iter().rposition(|&x| x == v).expect("on the stack");
                let mut component: Vec<String> = self.stack.drain(at..).map(str::to_string).collect();
                if component.len() > 1 {
                    component.sort();
                    self.found.push(component);
                }
            }
        }
    }
    let mut tarjan = Tarjan { graph: &graph, index: BTreeMap::new(), stack: Vec::new(), found: Vec::new() };
    for v in graph.keys() {
        if !tarjan.index.contains_key(v.as_str()) {
            tarjan.visit(v);
        }
    }
    tarjan.found.sort();
    tarjan.found
}

fn known(circle: &[String]) -> bool {
    KNOWN_CIRCLES.iter().any(|k| k.len() == circle.len() && k.iter().zip(circle).all(|(a, b)| a == b))
}

#[test]
fn every_top_level_module_has_a_layer() {
    let rank = rank_of();
    let tops: BTreeSet<String> = sources().iter().map(|s| top(&s.module).to_string()).collect();
    let layered: BTreeSet<String> = rank.keys().map(|m| m.to_string()).collect();
    assert_eq!(tops, layered);
}

#[test]
fn no_module_refers_to_its_own_layer_or_above() {
    assert_eq!(upward_edges(&sources()), Vec::<String>::new());
}

#[test]
fn the_module_graph_has_no_circle() {
    let found = circles(&sources());
    let unknown: Vec<&Vec<String>> = found.iter().filter(|c| !known(c)).collect();
    assert!(unknown.is_empty(), "circles: {unknown:?}");
    for k in KNOWN_CIRCLES {
        assert!(
            found.iter().any(|c| known(c) && c.len() == k.len()),
            "{k:?} is no longer a circle: remove it"
        );
    }
}

#[test]
fn lib_rs_only_declares_and_re_exports() {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    let mut in_use = false;
    for line in text.lines() {
        let t = line.trim();
        let ok = in_use
            || t.is_empty()
            || t.starts_with("//")
            || t.starts_with("#![")
            || (t.starts_with("pub mod ") && t.ends_with(';'))
            || t.starts_with("pub use ");
        assert!(ok, "lib.rs: {line:?}");
        if t.starts_with("pub use ") || in_use {
            in_use = !t.ends_with(';');
        }
    }
}

/// The sources with `planted` put first in the file of module `module` (before its
/// unit tests, which the circle check does not read).
fn planted(module: &str, planted: &str) -> Vec<Source> {
    let mut all = sources();
    let file = all.iter_mut().find(|s| s.module == module).expect("the module exists");
    file.text = format!("{planted}\n{}", file.text);
    all
}

#[test]
fn a_planted_upward_edge_is_caught() {
    for (module, line, expected) in [
        (
            "safety::zones",
            "use crate::simulation::engine::Simulation;",
            "safety::zones -> simulation::engine",
        ),
        ("world::guidance", "/// See [`crate::control::apf`].", "world::guidance -> control::apf"),
        ("control::apf", "use crate::{math::Vector, scenario::Scenario};", "control::apf -> scenario"),
        ("control::apf", "use crate::metrics::run::METRIC_NAMES;", "control::apf -> metrics::run"),
        ("optimizers::pso", "use crate::world::neighbors::Neighbor;", "optimizers::pso -> world::neighbors"),
        (
            "metrics::run",
            "use super::super::control::field::apf_acceleration;",
            "metrics::run -> control::field",
        ),
        (
            "filter::step",
            "use crate::simulation::{\n    engine::Simulation,\n    run::run,\n};",
            "filter::step -> simulation::engine",
        ),
    ] {
        let problems = upward_edges(&planted(module, line));
        assert!(problems.iter().any(|p| p == expected), "{line}: {problems:?}");
        assert!(problems.iter().all(|p| p.starts_with(module)), "{line}: {problems:?}");
    }
}

#[test]
fn a_planted_circle_is_caught_and_a_doc_link_or_test_is_not_one() {
    let circle = circles(&planted("simulation::frame::check", "use crate::simulation::engine::Simulation;"));
    assert!(
        circle.iter().any(|c| c.contains(&"simulation::engine".to_string())
            && c.contains(&"simulation::frame::check".to_string())),
        "{circle:?}"
    );
    // Inside a folder: a child that names its parent, which uses it.
    let circle = circles(&planted("world::neighbors::grid", "use super::NeighborLists;"));
    assert!(circle.iter().any(|c| c == &["world::neighbors", "world::neighbors::grid"]), "{circle:?}");
    let doc = planted("simulation::frame::check", "/// See [`crate::simulation::engine::Simulation`].");
    let mut test = sources();
    let check = test.iter_mut().find(|s| s.module == "simulation::frame::check").expect("the module exists");
    assert!(check.text.contains("#[cfg(test)]\nmod tests {"), "a file with unit tests");
    check.text = check.text.replace(
        "#[cfg(test)]\nmod tests {",
        "#[cfg(test)]\nmod tests {\n    use crate::simulation::engine::Simulation;",
    );
    for sources in [doc, test] {
        assert!(circles(&sources).iter().all(|c| known(c)));
    }
}

#[test]
fn references_resolve_to_the_longest_module_prefix() {
    let modules: BTreeSet<String> = [
        "world",
        "world::neighbors",
        "world::neighbors::grid",
        "simulation",
        "simulation::frame",
        "simulation::frame::check",
    ]
    .into_iter()
    .map(str::to_string)
    .collect();
    let found = references(
        "simulation::frame",
        "use crate::world::{neighbors::{Neighbor, grid}, self};\nuse check::require_frame_fits;",
        &modules,
    );
    let expected: BTreeSet<String> =
        ["world", "world::neighbors", "world::neighbors::grid", "simulation::frame::check"]
            .into_iter()
            .map(str::to_string)
            .collect();
    assert_eq!(found, expected);
    let found = references("world::neighbors::grid", "use super::super::neighbors::Neighbor;", &modules);
    assert_eq!(found, ["world::neighbors".to_string()].into_iter().collect());
}

/// The binding (`crates/fsapio-py`) mirrors the core folder for folder: each of its
/// folders binds the core folder of the same name, and each of its files inside a
/// folder is named after a file or folder of that core folder (or is the folder's
/// `mod.rs`), so a reader finds the binding of `simulation/frame/` in
/// `simulation/frame.rs`.
#[test]
fn the_binding_mirrors_the_core() {
    let core = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let binding = core.join("../../fsapio-py/src");
    let mut mismatches = Vec::new();
    for entry in std::fs::read_dir(&binding).unwrap() {
        let folder = entry.unwrap().path();
        if !folder.is_dir() {
            continue;
        }
        let name = folder.file_name().unwrap().to_string_lossy().into_owned();
        let core_folder = core.join(&name);
        if !core_folder.is_dir() {
            mismatches.push(format!("binding folder {name}/ has no core folder"));
            continue;
        }
        for file in std::fs::read_dir(&folder).unwrap() {
            let file = file.unwrap().path();
            let stem = file.file_stem().unwrap().to_string_lossy().into_owned();
            let in_core =
                core_folder.join(format!("{stem}.rs")).is_file() || core_folder.join(&stem).is_dir();
            if stem != "mod" && !in_core {
                mismatches.push(format!("binding {name}/{stem}.rs has no core {name}/{stem}"));
            }
        }
    }
    assert!(mismatches.is_empty(), "{mismatches:#?}");
}
