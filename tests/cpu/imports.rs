//! The house's layering, checked over the sources: no two files import each other,
//! directly or around a loop, and each top-level module imports only from the layers
//! below it (README, "Layout"). An import is a `crate::`, `super::` or `self::` path,
//! in a `use` (braces expanded) or inline; it names the file of its longest prefix
//! that is a module file. A `mod.rs` naming its own children (`pub use solver::…`) is
//! the module's own surface, not an import.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, lowest first: a module may import from the layers before its own.
const LAYERS: [&[&str]; 8] =
    [&["scene"], &["sim"], &["surface"], &["gpu", "io"], &["drive"], &["study"], &["view"], &["cli"]];

type Module = Vec<String>;

/// Every `.rs` file under `src/` as its module path (`src/gpu/mod.rs` → `gpu`).
fn modules(root: &Path) -> BTreeMap<Module, PathBuf> {
    fn walk(dir: &Path, prefix: &[String], out: &mut BTreeMap<Module, PathBuf>) {
        for entry in std::fs::read_dir(dir).expect("src/ is readable") {
            let path = entry.expect("a directory entry").path();
            let name = path.file_stem().and_then(|s| s.to_str()).expect("a UTF-8 name").to_string();
            if path.is_dir() {
                let mut p = prefix.to_vec();
                p.push(name);
                walk(&path, &p, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let mut m = prefix.to_vec();
                if !matches!(name.as_str(), "mod" | "lib" | "main") {
                    m.push(name);
                }
                out.insert(m, path);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(root, &[], &mut out);
    out
}

/// The source without comments, strings and character literals (doc links and
/// messages that name paths are not imports).
fn code_of(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let end = src[i + 2..].find("*/").map_or(b.len(), |k| i + 2 + k + 2);
            i = end;
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i] == b'r' && b[i..].starts_with(b"r#\"") {
            let end = src[i + 3..].find("\"#").map_or(b.len(), |k| i + 3 + k + 2);
            i = end;
            out.push_str("\"\"");
        } else if b[i] == b'\'' && i + 2 < b.len() && (b[i + 2] == b'\'' || b[i + 1] == b'\\') {
            // A character literal ('x', '\n'); a lifetime has no closing quote.
            let end = src[i + 1..].find('\'').map_or(b.len(), |k| i + 1 + k + 1);
            i = end;
        } else {
            let ch = src[i..].chars().next().expect("a char");
            out.push(ch);
            i += ch.len_utf8();
        }
    }
    out
}

/// The paths a `use` tree names, braces expanded: `a::{b, c::{d}}` → a::b, a::c::d.
fn expand(tree: &str) -> Vec<String> {
    let tree: String = tree.chars().filter(|c| !c.is_whitespace()).collect();
    let Some(open) = tree.find('{') else {
        return vec![tree.split(" as ").next().unwrap_or("").to_string()];
    };
    let prefix = &tree[..open];
    let inner = &tree[open + 1..tree.rfind('}').expect("a closing brace")];
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (k, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..k]);
                start = k + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .iter()
        .filter(|p| !p.is_empty())
        .flat_map(|p| expand(p).into_iter().map(move |q| format!("{prefix}{q}")))
        .collect()
}

/// The module files that the code of module `me` imports.
fn imports(code: &str, me: &Module, all: &BTreeMap<Module, PathBuf>) -> BTreeSet<Module> {
    let mut paths = Vec::new();
    let mut rest = String::new();
    let mut text = code;
    // `use` items first (their trees expanded), then inline paths in what is left.
    while let Some(k) = find_use(text) {
        rest.push_str(&text[..k]);
        let end = text[k..].find(';').map_or(text.len(), |e| k + e);
        let tree = text[k..end].trim_start_matches("pub(crate)").trim_start_matches("pub").trim_start();
        paths.extend(expand(tree.trim_start_matches("use").trim()));
        text = &text[(end + 1).min(text.len())..];
    }
    rest.push_str(text);
    let word = |c: char| c.is_alphanumeric() || c == '_';
    for (k, _) in rest.match_indices("::") {
        let start = rest[..k].rfind(|c: char| !word(c)).map_or(0, |s| s + 1);
        let head = &rest[start..k];
        if matches!(head, "crate" | "super" | "self") && (start == 0 || !rest[..start].ends_with("::")) {
            let len = rest[start..].find(|c: char| !(word(c) || c == ':')).unwrap_or(rest.len() - start);
            paths.push(rest[start..start + len].to_string());
        }
    }
    let mut out = BTreeSet::new();
    for path in paths {
        let mut segs: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
        let mut base: Module = match segs.first() {
            Some(&"crate") => Vec::new(),
            // `self` is the file's module, `super` its parent (a `mod.rs` is its
            // folder's module, so the same rule holds there).
            Some(&"self") => me.clone(),
            Some(&"super") => me[..me.len().saturating_sub(1)].to_vec(),
            _ => continue,
        };
        segs.remove(0);
        while segs.first() == Some(&"super") {
            base.pop();
            segs.remove(0);
        }
        base.extend(segs.iter().map(|s| s.to_string()));
        while !base.is_empty() && !all.contains_key(&base) {
            base.pop();
        }
        if &base != me {
            out.insert(base);
        }
    }
    out
}

/// The byte offset of the next `use` item (not `fn use_…` or `reuse`).
fn find_use(text: &str) -> Option<usize> {
    let mut from = 0;
    while let Some(k) = text[from..].find("use ") {
        let at = from + k;
        let before = text[..at].chars().next_back();
        if before.is_none_or(|c| !(c.is_alphanumeric() || c == '_')) {
            return Some(at);
        }
        from = at + 4;
    }
    None
}

/// The import graph of `src/`.
fn graph() -> BTreeMap<Module, BTreeSet<Module>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let all = modules(&root);
    all.iter()
        .map(|(m, path)| {
            let code = code_of(&std::fs::read_to_string(path).expect("a source file"));
            (m.clone(), imports(&code, m, &all))
        })
        .collect()
}

/// Tarjan's strongly connected components with more than one member.
fn cycles(g: &BTreeMap<Module, BTreeSet<Module>>) -> Vec<Vec<Module>> {
    struct T<'a> {
        g: &'a BTreeMap<Module, BTreeSet<Module>>,
        index: BTreeMap<&'a Module, usize>,
        low: BTreeMap<&'a Module, usize>,
        stack: Vec<&'a Module>,
        on: BTreeSet<&'a Module>,
        out: Vec<Vec<Module>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a Module) {
        let n = t.index.len();
        t.index.insert(v, n);
        t.low.insert(v, n);
        t.stack.push(v);
        t.on.insert(v);
        for w in t.g.get(v).into_iter().flatten() {
            let Some((w, _)) = t.g.get_key_value(w) else { continue };
            if !t.index.contains_key(w) {
                visit(t, w);
                let l = t.low[w].min(t.low[v]);
                t.low.insert(v, l);
            } else if t.on.contains(w) {
                let l = t.index[w].min(t.low[v]);
                t.low.insert(v, l);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                comp.push(w.clone());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                t.out.push(comp);
            }
        }
    }
    let mut t =
        T { g, index: BTreeMap::new(), low: BTreeMap::new(), stack: Vec::new(), on: BTreeSet::new(), out: Vec::new() };
    for v in g.keys() {
        if !t.index.contains_key(v) {
            visit(&mut t, v);
        }
    }
    t.out
}

fn name(m: &Module) -> String {
    if m.is_empty() { "lib".into() } else { m.join("/") }
}

#[test]
fn no_file_imports_itself_around_a_loop() {
    let g = graph();
    assert!(g.len() > 50 && g.values().map(BTreeSet::len).sum::<usize>() > 200, "the sources were read and parsed");
    let found: Vec<String> = cycles(&g).iter().map(|c| c.iter().map(name).collect::<Vec<_>>().join(" ↔ ")).collect();
    assert!(found.is_empty(), "import cycles between files:\n{}", found.join("\n"));
}

#[test]
fn modules_import_only_from_the_layers_below() {
    let layer = |m: &Module| m.first().and_then(|top| LAYERS.iter().position(|l| l.contains(&top.as_str())));
    let mut wrong = BTreeSet::new();
    for (from, to) in graph().iter().flat_map(|(f, ts)| ts.iter().map(move |t| (f, t))) {
        let (Some(a), Some(b)) = (layer(from), layer(to)) else { continue };
        if from[0] != to[0] && b >= a {
            wrong.insert(format!("{} imports {}", name(from), name(to)));
        }
    }
    assert!(
        wrong.is_empty(),
        "imports against the layers {LAYERS:?}:\n{}",
        wrong.into_iter().collect::<Vec<_>>().join("\n")
    );
}

#[test]
fn the_parser_finds_what_it_should() {
    let all: BTreeMap<Module, PathBuf> = [vec![], vec!["a".into()], vec!["a".into(), "b".into()], vec!["c".into()]]
        .into_iter()
        .map(|m| (m, PathBuf::new()))
        .collect();
    let me: Module = vec!["a".into(), "b".into()];
    let code =
        code_of("use super::{x, super::c::{y, z}};\n// crate::c::q\nfn f() { let s = \"crate::c\"; crate::a::go(); }");
    let got = imports(&code, &me, &all);
    let want: BTreeSet<Module> = [vec!["a".to_string()], vec!["c".to_string()]].into_iter().collect();
    assert_eq!(got, want);
    // A loop of two is found; a chain is not.
    let g: BTreeMap<Module, BTreeSet<Module>> = [
        (vec!["p".to_string()], [vec!["q".to_string()]].into_iter().collect()),
        (vec!["q".to_string()], [vec!["p".to_string()]].into_iter().collect()),
        (vec!["r".to_string()], [vec!["p".to_string()]].into_iter().collect()),
    ]
    .into_iter()
    .collect();
    assert_eq!(cycles(&g).len(), 1);
    assert_eq!(cycles(&g)[0].len(), 2);
}
