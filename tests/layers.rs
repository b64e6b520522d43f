//! One-way dependencies, checked (issue #12, item 2).
//!
//! Reads every `src/**/*.rs`, resolves each `use crate::…`, `use super::…`, `use self::…`,
//! `use child::…` and inline `crate::…` / `super::…` path (and `brume::…` in the binary) to the
//! file that defines the item, following `use` re-exports, and fails if
//!
//! - any two files import each other, directly or round a loop;
//! - any import points up, or sideways, the layer order that `docs/architecture.md` draws
//!   (its table between `<!-- layers -->` and `<!-- /layers -->`), so the top-level modules
//!   cannot form a cycle either.
//!
//! A module's file (`mod.rs`) declaring and re-exporting its own children is the module tree,
//! not a dependency: edges from a file to files below it in the module tree are not counted
//! (an edge from a child up to its parent is). Comments, doc links and string literals are
//! not imports.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Which crate a file belongs to: the library (`lib.rs`) or the binary (`main.rs` + `cli/`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Krate {
    Lib,
    Bin,
}

/// A module: its crate and its path below the crate root.
type ModPath = (Krate, Vec<String>);

/// One `use` binding in a module: `name` stands for the absolute path `target`.
#[derive(Debug, Clone)]
struct Binding {
    name: Option<String>, // None: a glob (`use x::*`)
    target: ModPath,
    public: bool,
}

/// A path found in a file, already made absolute.
#[derive(Debug, Clone)]
struct PathRef {
    target: ModPath,
    glob: bool,
    line: usize,
    text: String,
}

#[derive(Default)]
struct Crawl {
    /// Module → the file that holds it (file modules and inline `mod x { … }`).
    module_file: BTreeMap<ModPath, String>,
    /// Module → its `use` bindings (what `super::name` and re-exports resolve through).
    bindings: BTreeMap<ModPath, Vec<Binding>>,
    /// File → every path it names.
    refs: BTreeMap<String, Vec<PathRef>>,
    /// File → its module.
    file_module: BTreeMap<String, ModPath>,
}

/// An import from one file to another.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Edge {
    from: String,
    to: String,
    line: usize,
    text: String,
}

// ---------------------------------------------------------------------------------------
// Lexing: blank comments and literals, then split into tokens with line numbers.

/// `src` with comments, strings and char literals replaced by spaces (newlines kept).
fn blank_non_code(src: &str) -> Vec<char> {
    let c: Vec<char> = src.chars().collect();
    let mut out = c.clone();
    let blank = |out: &mut Vec<char>, from: usize, to: usize| {
        for ch in out.iter_mut().take(to.min(c.len())).skip(from) {
            if *ch != '\n' {
                *ch = ' ';
            }
        }
    };
    let mut i = 0;
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            let end = (i..c.len()).find(|&j| c[j] == '\n').unwrap_or(c.len());
            blank(&mut out, i, end);
            i = end;
        } else if c[i] == '/' && next == Some('*') {
            let (mut depth, mut j) = (1, i + 2);
            while j < c.len() && depth > 0 {
                if c[j] == '/' && c.get(j + 1) == Some(&'*') {
                    depth += 1;
                    j += 1;
                } else if c[j] == '*' && c.get(j + 1) == Some(&'/') {
                    depth -= 1;
                    j += 1;
                }
                j += 1;
            }
            blank(&mut out, i, j);
            i = j;
        } else if c[i] == 'r' && (next == Some('"') || next == Some('#')) && !ident_char(&c, i) {
            // Raw string r"…" / r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= c.len() {
                    break;
                }
                if c[j] == '"' && (0..hashes).all(|h| c.get(j + 1 + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            blank(&mut out, i, j);
            i = j;
        } else if c[i] == '"' {
            let mut j = i + 1;
            while j < c.len() && c[j] != '"' {
                j += if c[j] == '\\' { 2 } else { 1 };
            }
            blank(&mut out, i, j + 1);
            i = j + 1;
        } else if c[i] == '\'' {
            // A char literal ('x', '\n', '\u{…}'), or a lifetime ('a).
            let end = if next == Some('\\') {
                (i + 2..c.len()).find(|&j| c[j] == '\'')
            } else if c.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            match end {
                Some(e) => {
                    blank(&mut out, i, e + 1);
                    i = e + 1;
                }
                None => i += 1,
            }
        } else {
            i += 1;
        }
    }
    out
}

/// Whether `c[i]` continues an identifier that started before it.
fn ident_char(c: &[char], i: usize) -> bool {
    i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_')
}

/// Identifiers, `::` and single punctuation characters, each with its line.
fn tokens(code: &[char]) -> Vec<(String, usize)> {
    let (mut out, mut line, mut i) = (Vec::new(), 1, 0);
    while i < code.len() {
        let ch = code[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch.is_alphanumeric() || ch == '_' {
            let start = i;
            while i < code.len() && (code[i].is_alphanumeric() || code[i] == '_') {
                i += 1;
            }
            out.push((code[start..i].iter().collect(), line));
        } else if ch == ':' && code.get(i + 1) == Some(&':') {
            out.push(("::".into(), line));
            i += 2;
        } else {
            out.push((ch.to_string(), line));
            i += 1;
        }
    }
    out
}

// ---------------------------------------------------------------------------------------
// Parsing: `use` trees, inline paths and inline modules.

/// Makes `segs` (as written in module `at`) absolute; None for an extern crate's path.
fn absolute(crawl: &Crawl, at: &ModPath, segs: &[String]) -> Option<ModPath> {
    let (krate, here) = at;
    let first = segs.first()?;
    let mut base = match first.as_str() {
        "crate" => (*krate, Vec::new()),
        "self" => at.clone(),
        "super" => {
            let mut m = here.clone();
            let mut rest = segs;
            while rest.first().map(String::as_str) == Some("super") {
                m.pop();
                rest = &rest[1..];
            }
            let mut m = (*krate, m);
            m.1.extend(rest.iter().cloned());
            return Some(m);
        }
        "brume" if *krate == Krate::Bin => (Krate::Lib, Vec::new()),
        name => {
            // A child module of this one, named without `self::`.
            let mut child = at.clone();
            child.1.push(name.to_string());
            if crawl.module_file.contains_key(&child) {
                let mut m = child;
                m.1.extend(segs[1..].iter().cloned());
                return Some(m);
            }
            return None;
        }
    };
    base.1.extend(segs[1..].iter().cloned());
    Some(base)
}

/// The paths of a use tree starting at `toks[*i]`, up to its `;` or enclosing `,`/`}`.
/// Each is (segments, glob, alias).
fn use_tree(
    toks: &[(String, usize)],
    i: &mut usize,
    prefix: &[String],
) -> Vec<(Vec<String>, bool, Option<String>)> {
    let mut segs = prefix.to_vec();
    let mut out = Vec::new();
    while *i < toks.len() {
        let t = toks[*i].0.as_str();
        match t {
            "::" => *i += 1,
            "{" => {
                *i += 1;
                loop {
                    out.extend(use_tree(toks, i, &segs));
                    match toks.get(*i).map(|t| t.0.as_str()) {
                        Some(",") => *i += 1,
                        Some("}") => {
                            *i += 1;
                            break;
                        }
                        _ => break,
                    }
                    if toks.get(*i).map(|t| t.0.as_str()) == Some("}") {
                        *i += 1;
                        break;
                    }
                }
                return out;
            }
            "*" => {
                *i += 1;
                out.push((segs, true, None));
                return out;
            }
            "as" => {
                let alias = toks.get(*i + 1).map(|t| t.0.clone());
                *i += 2;
                out.push((segs, false, alias));
                return out;
            }
            ";" | "," | "}" => {
                if segs.len() > prefix.len() {
                    out.push((segs, false, None));
                }
                return out;
            }
            "self" if segs.len() == prefix.len() && !prefix.is_empty() => {
                // `use a::b::{self}` binds `b`.
                *i += 1;
                out.push((segs, false, None));
                return out;
            }
            _ => {
                segs.push(t.to_string());
                *i += 1;
            }
        }
    }
    out
}

fn is_ident(t: &str) -> bool {
    t.chars().next().is_some_and(|c| c.is_alphabetic() || c == '_')
}

/// Records the modules of one file (itself and its inline `mod x { … }`s).
fn declare_modules(crawl: &mut Crawl, file: &str, module: &ModPath, toks: &[(String, usize)]) {
    crawl.module_file.insert(module.clone(), file.to_string());
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut depth = 0;
    for (k, (t, _)) in toks.iter().enumerate() {
        match t.as_str() {
            "{" => {
                if k >= 2 && toks[k - 2].0 == "mod" && is_ident(&toks[k - 1].0) {
                    stack.push((toks[k - 1].0.clone(), depth));
                    let mut m = module.clone();
                    m.1.extend(stack.iter().map(|s| s.0.clone()));
                    crawl.module_file.insert(m, file.to_string());
                }
                depth += 1;
            }
            "}" => {
                depth -= 1;
                if stack.last().is_some_and(|s| s.1 == depth) {
                    stack.pop();
                }
            }
            _ => {}
        }
    }
}

/// Records one file's `use` bindings and every path it names.
fn parse_paths(crawl: &mut Crawl, file: &str, module: &ModPath, toks: &[(String, usize)]) {
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut depth = 0;
    let mut refs = Vec::new();
    let mut k = 0;
    while k < toks.len() {
        let here = {
            let mut m = module.clone();
            m.1.extend(stack.iter().map(|s| s.0.clone()));
            m
        };
        let t = toks[k].0.as_str();
        let prev = if k > 0 { toks[k - 1].0.as_str() } else { "" };
        if t == "{" {
            if k >= 2 && toks[k - 2].0 == "mod" && is_ident(prev) {
                stack.push((prev.to_string(), depth));
            }
            depth += 1;
            k += 1;
        } else if t == "}" {
            depth -= 1;
            if stack.last().is_some_and(|s| s.1 == depth) {
                stack.pop();
            }
            k += 1;
        } else if t == "use" && prev != "::" {
            let public =
                k >= 1 && (prev == "pub" || (prev == ")" && k >= 4 && toks[k - 4].0 == "pub"));
            let line = toks[k].1;
            k += 1;
            if toks.get(k).map(|t| t.0.as_str()) == Some("::") {
                k += 1; // `use ::extern_crate::…`
            }
            for (segs, glob, alias) in use_tree(toks, &mut k, &[]) {
                let Some(target) = absolute(crawl, &here, &segs) else { continue };
                let name = if glob { None } else { alias.or_else(|| target.1.last().cloned()) };
                if name.as_deref() != Some("_") {
                    crawl.bindings.entry(here.clone()).or_default().push(Binding {
                        name,
                        target: target.clone(),
                        public,
                    });
                }
                refs.push(PathRef {
                    target,
                    glob,
                    line,
                    text: format!("use {}{}", segs.join("::"), if glob { "::*" } else { "" }),
                });
            }
        } else if (t == "crate"
            || t == "super"
            || t == "self"
            || (t == "brume" && module.0 == Krate::Bin))
            && prev != "::"
            && toks.get(k + 1).map(|t| t.0.as_str()) == Some("::")
        {
            let line = toks[k].1;
            let mut segs = vec![t.to_string()];
            k += 1;
            while toks.get(k).map(|t| t.0.as_str()) == Some("::")
                && toks.get(k + 1).is_some_and(|t| is_ident(&t.0))
            {
                segs.push(toks[k + 1].0.clone());
                k += 2;
            }
            if let Some(target) = absolute(crawl, &here, &segs) {
                refs.push(PathRef { target, glob: false, line, text: segs.join("::") });
            }
        } else {
            k += 1;
        }
    }
    crawl.refs.insert(file.to_string(), refs);
}

// ---------------------------------------------------------------------------------------
// Resolution: a path → the file that defines its item.

/// The file that defines what `path` names, following `use` re-exports.
fn resolve(crawl: &Crawl, path: &ModPath, hops: usize) -> Option<String> {
    let (krate, segs) = path;
    let k = (0..=segs.len())
        .rev()
        .find(|&k| crawl.module_file.contains_key(&(*krate, segs[..k].to_vec())))?;
    let module = (*krate, segs[..k].to_vec());
    if k < segs.len() && hops < 16 {
        let name = &segs[k];
        let bound = crawl
            .bindings
            .get(&module)
            .and_then(|b| b.iter().find(|b| b.name.as_deref() == Some(name)));
        if let Some(b) = bound {
            let mut next = b.target.clone();
            next.1.extend(segs[k + 1..].iter().cloned());
            if next != *path {
                return resolve(crawl, &next, hops + 1)
                    .or_else(|| Some(crawl.module_file[&module].clone()));
            }
        }
    }
    Some(crawl.module_file[&module].clone())
}

/// Files a glob import of `module` reaches: the module's file and what it re-exports.
fn glob_targets(crawl: &Crawl, module: &ModPath, hops: usize, out: &mut BTreeSet<String>) {
    let Some(file) = resolve(crawl, module, 0) else { return };
    out.insert(file);
    if hops > 8 {
        return;
    }
    for b in crawl.bindings.get(module).into_iter().flatten().filter(|b| b.public) {
        if b.name.is_some() {
            out.extend(resolve(crawl, &b.target, 0));
        } else {
            glob_targets(crawl, &b.target, hops + 1, out);
        }
    }
}

/// Whether module `a` is a strict ancestor of module `b` (`sky` of `sky::hosek`).
fn is_ancestor(a: &ModPath, b: &ModPath) -> bool {
    a.0 == b.0 && a.1.len() < b.1.len() && b.1.starts_with(&a.1)
}

/// Every file-to-file import under `root` (the crate's `src/`).
fn edges(root: &Path) -> Vec<Edge> {
    let mut files = Vec::new();
    walk(root, &mut files);
    files.sort();
    let mut crawl = Crawl::default();
    let mut lexed = Vec::new();
    for path in &files {
        let rel = path.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/");
        let module = module_of(&rel);
        let toks = tokens(&blank_non_code(&std::fs::read_to_string(path).unwrap()));
        declare_modules(&mut crawl, &format!("src/{rel}"), &module, &toks);
        crawl.file_module.insert(format!("src/{rel}"), module.clone());
        lexed.push((format!("src/{rel}"), module, toks));
    }
    for (file, module, toks) in &lexed {
        parse_paths(&mut crawl, file, module, toks);
    }
    let mut out = BTreeSet::new();
    for (from, refs) in &crawl.refs {
        for r in refs {
            let mut to = BTreeSet::new();
            if r.glob {
                glob_targets(&crawl, &r.target, 0, &mut to);
            } else {
                to.extend(resolve(&crawl, &r.target, 0));
            }
            for to in to {
                if to != *from && !is_ancestor(&crawl.file_module[from], &crawl.file_module[&to]) {
                    out.insert(Edge { from: from.clone(), to, line: r.line, text: r.text.clone() });
                }
            }
        }
    }
    out.into_iter().collect()
}

fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            walk(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module of a file under `src/`: `sky/hosek.rs` → (Lib, [sky, hosek]); `main.rs` and
/// `cli/…` are the binary.
fn module_of(rel: &str) -> ModPath {
    let mut segs: Vec<String> = rel.trim_end_matches(".rs").split('/').map(String::from).collect();
    if segs.last().is_some_and(|s| s == "mod") {
        segs.pop();
    }
    match segs.first().map(String::as_str) {
        Some("lib") if segs.len() == 1 => (Krate::Lib, vec![]),
        Some("main") if segs.len() == 1 => (Krate::Bin, vec![]),
        Some("cli") | Some("bin") => (Krate::Bin, segs),
        _ => (Krate::Lib, segs),
    }
}

// ---------------------------------------------------------------------------------------
// Checks.

/// The import loops among `edges`: each strongly connected set of two or more files, with
/// the edges inside it. Tarjan's algorithm.
fn cycles(edges: &[Edge]) -> Vec<Vec<Edge>> {
    let mut adj: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for e in edges {
        adj.entry(&e.from).or_default().push(&e.to);
        adj.entry(&e.to).or_default();
    }
    struct T<'a> {
        adj: &'a BTreeMap<&'a str, Vec<&'a str>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<BTreeSet<&'a str>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let n = t.index.len();
        t.index.insert(v, n);
        t.low.insert(v, n);
        t.stack.push(v);
        t.on.insert(v);
        for &w in &t.adj[v] {
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut scc = BTreeSet::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                scc.insert(w);
                if w == v {
                    break;
                }
            }
            if scc.len() > 1 {
                t.out.push(scc);
            }
        }
    }
    let mut t = T {
        adj: &adj,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: vec![],
        on: BTreeSet::new(),
        out: vec![],
    };
    for &v in adj.keys() {
        if !t.index.contains_key(v) {
            visit(&mut t, v);
        }
    }
    t.out
        .iter()
        .map(|scc| {
            edges
                .iter()
                .filter(|e| scc.contains(e.from.as_str()) && scc.contains(e.to.as_str()))
                .cloned()
                .collect()
        })
        .collect()
}

/// The top-level module of a file: `src/sky/hosek.rs` → `sky`; the binary is `cli`.
fn top_level(file: &str) -> String {
    match module_of(file.trim_start_matches("src/")) {
        (Krate::Bin, _) => "cli".into(),
        (Krate::Lib, segs) => segs.first().cloned().unwrap_or_else(|| "lib".into()),
    }
}

/// The layer table of `docs/architecture.md`: module → layer number (higher imports lower).
/// Rows look like `  7  integrator, lights   what they own`: number, modules, comment,
/// separated by two or more spaces.
fn layers(doc: &str) -> BTreeMap<String, u32> {
    let start =
        doc.find("<!-- layers -->").expect("docs/architecture.md: no <!-- layers --> marker");
    let end =
        doc.find("<!-- /layers -->").expect("docs/architecture.md: no <!-- /layers --> marker");
    let mut out = BTreeMap::new();
    for line in doc[start..end].lines() {
        let cols: Vec<&str> =
            line.trim().split("  ").map(str::trim).filter(|c| !c.is_empty()).collect();
        let Some(n) = cols.first().and_then(|c| c.parse::<u32>().ok()) else { continue };
        for m in cols.get(1).into_iter().flat_map(|c| c.split(',')).map(str::trim) {
            assert!(
                out.insert(m.to_string(), n).is_none(),
                "docs/architecture.md lists `{m}` twice"
            );
        }
    }
    out
}

/// The test-support module (`src/testing/`), importable from any layer's unit tests.
const TEST_SUPPORT: &str = "testing";

/// The imports that point up or sideways in the layer order (and modules the table misses).
fn layer_violations(edges: &[Edge], layers: &BTreeMap<String, u32>) -> Vec<String> {
    let mut out = Vec::new();
    for e in edges {
        let (a, b) = (top_level(&e.from), top_level(&e.to));
        // `testing` is test support, compiled only under `cfg(test)` or the `testing`
        // feature: unit tests at every layer import it, and the compiler keeps other code
        // from it (`cargo build` without the feature fails on such an import).
        if a == b || b == TEST_SUPPORT {
            continue;
        }
        match (layers.get(&a), layers.get(&b)) {
            (Some(la), Some(lb)) if la > lb => {}
            (Some(la), Some(lb)) => out.push(format!(
                "{}:{}: `{}` imports {} (`{b}`, layer {lb}) from `{a}` (layer {la}): imports must point down",
                e.from, e.line, e.text, e.to
            )),
            _ => out.push(format!("{}:{}: `{}`: `{a}` or `{b}` is missing from the layer table", e.from, e.line, e.text)),
        }
    }
    out
}

fn describe(cycle: &[Edge]) -> String {
    cycle
        .iter()
        .map(|e| format!("  {}:{}: `{}` → {}", e.from, e.line, e.text, e.to))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Loops known and left for their owners, each the exact set of files in it. The test fails
/// when one of these is gone (delete its entry) or grows, as for any new loop. Empty now;
/// the last one, `integrator/{path,direct,volume}`, went when their shared types moved to
/// `integrator/tracer.rs`.
const PENDING_CYCLES: &[&[&str]] = &[];

fn files_of(cycle: &[Edge]) -> BTreeSet<&str> {
    cycle.iter().flat_map(|e| [e.from.as_str(), e.to.as_str()]).collect()
}

#[test]
fn no_file_imports_round_a_loop() {
    let edges = edges(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    assert!(edges.len() > 100, "only {} imports found: the parser is broken", edges.len());
    let loops = cycles(&edges);
    let pending =
        |c: &[Edge]| PENDING_CYCLES.iter().any(|p| files_of(c) == p.iter().copied().collect());
    let text: Vec<String> = loops.iter().filter(|c| !pending(c)).map(|c| describe(c)).collect();
    assert!(
        text.is_empty(),
        "{} import cycle(s) between files:\n{}",
        text.len(),
        text.join("\n\n")
    );
    for p in PENDING_CYCLES {
        let set: BTreeSet<&str> = p.iter().copied().collect();
        assert!(
            loops.iter().any(|c| files_of(c) == set),
            "the loop {p:?} is gone: delete it from PENDING_CYCLES"
        );
    }
}

#[test]
fn every_import_points_down_the_layer_order() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/architecture.md")).unwrap();
    let layers = layers(&doc);
    let edges = edges(&root.join("src"));
    for e in &edges {
        let m = top_level(&e.from);
        assert!(layers.contains_key(&m), "`{m}` ({}) is missing from the layer table", e.from);
    }
    let bad = layer_violations(&edges, &layers);
    assert!(
        bad.is_empty(),
        "{} import(s) against docs/architecture.md's layers:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

// ---------------------------------------------------------------------------------------
// Self-checks: the detectors find what they should on tiny inputs.

fn edge(from: &str, to: &str) -> Edge {
    Edge { from: from.into(), to: to.into(), line: 1, text: format!("use {to}") }
}

#[test]
fn cycle_detector_finds_a_loop_and_only_the_loop() {
    let g = [edge("a", "b"), edge("b", "c"), edge("c", "a"), edge("c", "d"), edge("d", "e")];
    let found = cycles(&g);
    assert_eq!(found.len(), 1);
    assert_eq!(found[0], vec![edge("a", "b"), edge("b", "c"), edge("c", "a")]);
    assert!(
        cycles(&[edge("a", "b"), edge("b", "c"), edge("a", "c")]).is_empty(),
        "a diamond is no loop"
    );
    assert_eq!(cycles(&[edge("x", "y"), edge("y", "x")]).len(), 1, "a two-file loop");
}

#[test]
fn layer_check_flags_an_upward_import() {
    let doc =
        "<!-- layers -->\n  2  app  top\n  1  sky, film  middle\n  0  math  leaf\n<!-- /layers -->";
    let l = layers(doc);
    assert_eq!(l["film"], 1);
    assert!(
        layer_violations(
            &[edge("src/app/x.rs", "src/sky/y.rs"), edge("src/sky/y.rs", "src/math/z.rs")],
            &l
        )
        .is_empty()
    );
    let up = layer_violations(&[edge("src/math/z.rs", "src/app/x.rs")], &l);
    assert!(
        up.len() == 1 && up[0].contains("src/math/z.rs") && up[0].contains("use src/app/x.rs"),
        "{up:?}"
    );
    assert_eq!(layer_violations(&[edge("src/sky/y.rs", "src/film/f.rs")], &l).len(), 1, "sideways");
}

#[test]
fn layer_check_lets_unit_tests_import_the_test_toolkit_only() {
    let l = layers(
        "<!-- layers -->\n  3  cli  top\n  2  testing  toolkit\n  1  math  leaf\n<!-- /layers -->",
    );
    // Any layer may import `testing`; `testing` itself still imports only downwards.
    assert!(layer_violations(&[edge("src/math/z.rs", "src/testing/chi2.rs")], &l).is_empty());
    let up = layer_violations(&[edge("src/testing/chi2.rs", "src/cli/x.rs")], &l);
    assert_eq!(up.len(), 1, "testing → cli points up: {up:?}");
}

#[test]
fn parser_resolves_uses_reexports_and_inline_modules() {
    let dir = std::env::temp_dir().join(format!("brume-layers-{}", std::process::id()));
    let w = |p: &str, s: &str| {
        let p = dir.join(p);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, s).unwrap();
    };
    w("lib.rs", "pub mod sky;\npub mod film;\n");
    w("sky/mod.rs", "mod model;\nmod hosek;\npub use model::{SkyModel, twilight};\n");
    w("sky/model.rs", "use super::hosek::Hosek;\npub struct SkyModel;\n");
    w(
        "sky/hosek.rs",
        "// use crate::film::Nope;\nconst S: &str = \"crate::film::x\";\npub struct Hosek;\nfn f() { crate::sky::twilight(); }\n#[cfg(test)]\nmod tests { use super::*; }\n",
    );
    w("film/mod.rs", "pub fn read() { let _ = crate::sky::SkyModel; }\n");
    let e = edges(&dir);
    std::fs::remove_dir_all(&dir).ok();
    let pairs: Vec<(&str, &str)> = e.iter().map(|e| (e.from.as_str(), e.to.as_str())).collect();
    assert!(pairs.contains(&("src/sky/model.rs", "src/sky/hosek.rs")), "{pairs:?}");
    assert!(
        pairs.contains(&("src/sky/hosek.rs", "src/sky/model.rs")),
        "follows the re-export: {pairs:?}"
    );
    assert!(pairs.contains(&("src/film/mod.rs", "src/sky/model.rs")), "{pairs:?}");
    assert!(
        !pairs.iter().any(|p| p.0 == "src/sky/hosek.rs" && p.1.starts_with("src/film")),
        "comments and strings: {pairs:?}"
    );
    assert!(
        !pairs.iter().any(|p| p.0 == "src/sky/mod.rs"),
        "a parent's re-exports are the module tree: {pairs:?}"
    );
    assert_eq!(cycles(&e).len(), 1, "model ↔ hosek");
}
