//! The module map of `docs/architecture.md` holds for the library's code: every `crate::`
//! path names a module the table lets its module import, and no two files refer to each
//! other. Comments and `#[cfg(test)]` modules are not read (a test may check a module against
//! any other as an independent value).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The rule table: module -> the modules it may import.
fn rules() -> BTreeMap<String, BTreeSet<String>> {
    let text = std::fs::read_to_string(Path::new(ROOT).join("docs/architecture.md")).unwrap();
    let start = text
        .find("| module | may import |")
        .expect("the rule table");
    let mut rules = BTreeMap::new();
    for line in text[start..].lines().skip(2) {
        if !line.starts_with('|') {
            break;
        }
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let names = |s: &str| -> BTreeSet<String> {
            s.split(',')
                .map(|t| t.trim().trim_matches('`').to_string())
                .filter(|t| !t.is_empty())
                .collect()
        };
        let module = cells[0].trim_matches('`').to_string();
        rules.insert(module, names(cells[1]));
    }
    assert!(rules.len() >= 10, "{rules:?}");
    rules
}

/// Every `.rs` file of the library (the binary's `cli/` and `main.rs` left out).
fn library_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                if p.file_name().unwrap() != "cli" {
                    walk(&p, out);
                }
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(&Path::new(ROOT).join("src"), &mut out);
    out.retain(|p| !p.ends_with("src/main.rs") && !p.ends_with("src/lib.rs"));
    out.sort();
    out
}

/// The code of a file: comments removed, `#[cfg(test)]` items left out (by brace depth).
fn code_lines(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut skip_depth: Option<i64> = None;
    let mut depth = 0i64;
    let mut pending_test = false;
    for (i, raw) in text.lines().enumerate() {
        let line = match raw.find("//") {
            Some(k) if !raw[..k].contains('"') => &raw[..k],
            _ => raw,
        };
        let opens = line.matches('{').count() as i64;
        let closes = line.matches('}').count() as i64;
        if skip_depth.is_none() && line.trim() == "#[cfg(test)]" {
            pending_test = true;
            continue;
        }
        if pending_test && opens > 0 {
            skip_depth = Some(depth);
            pending_test = false;
        }
        depth += opens - closes;
        if let Some(d) = skip_depth {
            if depth <= d {
                skip_depth = None;
            }
            continue;
        }
        if pending_test && line.trim_end().ends_with(';') {
            // `#[cfg(test)] mod tests;` or a test-only item on one line.
            pending_test = false;
            continue;
        }
        out.push((i + 1, line.to_string()));
    }
    out
}

/// The top-level module a file belongs to (`src/hand/lanes.rs` -> `hand`).
fn module_of(file: &Path) -> String {
    let rel = file.strip_prefix(Path::new(ROOT).join("src")).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

/// `crate::a::b::c` paths of a line, as their segments (grouped `crate::{..}` split).
fn crate_paths(line: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(k) = rest.find("crate::") {
        let before = rest[..k].chars().last();
        rest = &rest[k + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // `$crate::` or part of a longer name
        }
        if line[..line.len() - rest.len() - "crate::".len()].ends_with("(in ") {
            continue; // a visibility, `pub(in crate::hand)`
        }
        let seg: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
            .collect();
        out.push(
            seg.split("::")
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .collect(),
        );
    }
    out
}

/// The file a module path resolves to, walking from `dir` (`[hand, lanes, f]` ->
/// `src/hand/lanes.rs`; a folder's path ends at its `mod.rs`).
fn resolve(mut dir: PathBuf, segments: &[String]) -> Option<PathBuf> {
    let mut file = None;
    for s in segments {
        let f = dir.join(format!("{s}.rs"));
        let m = dir.join(s).join("mod.rs");
        if f.exists() {
            return Some(f);
        } else if m.exists() {
            file = Some(m);
            dir = dir.join(s);
        } else {
            break;
        }
    }
    file
}

/// The files a file refers to: `crate::` paths, `super::` paths, and for a `mod.rs` the
/// paths through its child modules (`child::item`); declarations and re-exports
/// (`mod x;`, `pub use x::..;`) are structure, not references.
fn references(file: &Path, lines: &[(usize, String)]) -> BTreeSet<PathBuf> {
    let src = Path::new(ROOT).join("src");
    let dir = file.parent().unwrap().to_path_buf();
    let is_mod = file.ends_with("mod.rs");
    let parent_dir = if is_mod {
        dir.parent().unwrap().to_path_buf()
    } else {
        dir.clone()
    };
    let own_dir = if is_mod { Some(dir.clone()) } else { None };
    let mut out = BTreeSet::new();
    // Inline modules (`mod avx2 { .. }`): their `super::` is this file.
    let (mut depth, mut inline): (i64, Vec<i64>) = (0, Vec::new());
    for (_, line) in lines {
        let t = line.trim();
        let item = t.strip_prefix("pub").map_or(t, |r| {
            r.strip_prefix('(')
                .and_then(|r| r.split_once(')'))
                .map_or(r, |(_, r)| r)
                .trim_start()
        });
        let opens_inline = item.starts_with("mod ") && t.ends_with('{');
        if opens_inline {
            inline.push(depth);
        }
        depth += line.matches('{').count() as i64 - line.matches('}').count() as i64;
        while inline.last().is_some_and(|d| depth <= *d) {
            inline.pop();
        }
        if opens_inline {
            continue;
        }
        if (t.starts_with("pub") && item.starts_with("use ")) || item.starts_with("mod ") {
            continue;
        }
        for p in crate_paths(line) {
            if let Some(f) = resolve(src.clone(), &p) {
                out.insert(f);
            }
        }
        let mut rest = line.as_str();
        while let Some(k) = rest.find("super::") {
            // A chain of `super::`, read from its first one.
            let mut ups = 0;
            rest = &rest[k..];
            while let Some(r) = rest.strip_prefix("super::") {
                ups += 1;
                rest = r;
            }
            // Inside an inline module the first `super`s climb to this file.
            let ups = ups - inline.len() as i64;
            let group = rest.starts_with('{');
            let body: String = if group {
                rest[1..].chars().take_while(|c| *c != '}').collect()
            } else {
                rest.chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                    .collect()
            };
            if ups <= 0 {
                continue;
            }
            let mut base = parent_dir.clone();
            for _ in 1..ups {
                base = base.parent().unwrap().to_path_buf();
            }
            for item in body.split(',') {
                let segs: Vec<String> = item
                    .trim()
                    .split("::")
                    .filter(|s| !s.is_empty())
                    .map(str::to_string)
                    .collect();
                let target = resolve(base.clone(), &segs).unwrap_or_else(|| {
                    let m = base.join("mod.rs");
                    if m.exists() {
                        m
                    } else {
                        src.join("lib.rs")
                    }
                });
                out.insert(target);
            }
        }
        if let (Some(own), true) = (&own_dir, inline.is_empty()) {
            for word in line.split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':')) {
                if let Some((head, _)) = word.split_once("::") {
                    if head.is_empty() || word.contains("super::") || word.contains("crate::") {
                        continue;
                    }
                    if let Some(f) = resolve(own.clone(), &[head.to_string()]) {
                        out.insert(f);
                    }
                }
            }
        }
    }
    out.remove(file);
    out
}

#[test]
fn imports_follow_the_module_map() {
    let rules = rules();
    let mut bad = Vec::new();
    for file in library_files() {
        let module = module_of(&file);
        let allowed = rules.get(&module).unwrap_or_else(|| {
            panic!(
                "{}: module '{module}' is not in docs/architecture.md",
                file.display()
            )
        });
        let text = std::fs::read_to_string(&file).unwrap();
        for (n, line) in code_lines(&text) {
            for p in crate_paths(&line) {
                let target = &p[0];
                if target != &module && !allowed.contains(target) && rules.contains_key(target) {
                    bad.push(format!(
                        "{}:{n}: {module} imports crate::{}",
                        file.display(),
                        p.join("::")
                    ));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "imports the module map forbids:\n{}",
        bad.join("\n")
    );
}

#[test]
fn no_two_files_refer_to_each_other() {
    let files = library_files();
    let refs: BTreeMap<PathBuf, BTreeSet<PathBuf>> = files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f).unwrap();
            (f.clone(), references(f, &code_lines(&text)))
        })
        .collect();
    let mut cycles = Vec::new();
    for (a, ra) in &refs {
        for b in ra {
            if a < b && refs.get(b).is_some_and(|rb| rb.contains(a)) {
                let short = |p: &Path| p.strip_prefix(ROOT).unwrap().display().to_string();
                cycles.push(format!("{} <-> {}", short(a), short(b)));
            }
        }
    }
    assert!(
        cycles.is_empty(),
        "files that refer to each other:\n{}",
        cycles.join("\n")
    );
}

/// The reader itself: comments and test modules are skipped, grouped and nested paths read.
#[test]
fn the_reader_reads_paths_and_skips_tests() {
    let text = "use crate::hand::Hand; // crate::db\nfn f() {}\n#[cfg(test)]\nmod tests {\n    use crate::plot::x;\n    fn g() { if true { } }\n}\nuse crate::object::{Object, Shape};\n";
    let lines = code_lines(text);
    let paths: Vec<Vec<String>> = lines.iter().flat_map(|(_, l)| crate_paths(l)).collect();
    assert_eq!(
        paths,
        vec![
            vec!["hand".to_string(), "Hand".into()],
            vec!["object".into()]
        ]
    );
    assert_eq!(lines.last().unwrap().0, 8);
}

/// `super::` inside an inline module climbs to this file first; a visibility is no
/// reference; a chain of `super`s climbs folders.
#[test]
fn the_reader_resolves_files() {
    let file = Path::new(ROOT).join("src/hand/lanes.rs");
    let text = "mod avx2 {\n    use super::Probe;\n    fn f(x: super::super::HandFrames) {}\n}\nuse super::model::Finger;\npub(in crate::hand) fn g() {}\n";
    let refs = references(&file, &code_lines(text));
    let hand = Path::new(ROOT).join("src/hand");
    let want: BTreeSet<PathBuf> = [hand.join("mod.rs"), hand.join("model.rs")].into();
    assert_eq!(refs, want);
}
