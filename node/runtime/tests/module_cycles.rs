//! No module cycles within the engine and the node crates: a module that uses another is
//! not used back by it, directly or through others (DESIGN.md, "How the code should feel":
//! a file is a room with one purpose; a cycle makes two rooms one). The `use` graph is read
//! from the sources: every `crate::`, `super::`, `self::` or child-module path, in `use`
//! items and in code alike, resolved to the longest module prefix it names. Comments and
//! string literals are skipped; inline modules (`mod tests { .. }`) are modules of their
//! own, so a test's `use super::*` is an edge from the test module to the tested one only.
//! The binaries' roots (`main.rs`) are crates of their own and only use the library.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The crates checked (every crate of the workspace), by source directory, relative to this
/// crate's manifest.
const CRATES: &[&str] = &[
    "../dynamics/src",
    "../runtime/src",
    "../control/src",
    "../cli/src",
    "../../bridges/src",
    "../../messages/contract/src",
    "../../messages/bus/src",
];

type ModPath = Vec<String>;

/// A source's tokens, each with its line.
type Tokens = Vec<(Tok, usize)>;

#[derive(Debug, PartialEq)]
enum Tok {
    Ident(String),
    PathSep,
    Punct(char),
}

/// Tokens (with their line) of a source, without comments, strings and character literals.
fn tokenize(src: &str) -> Tokens {
    let c: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    // Skips a quoted literal from its opening quote at `i`; `hashes` for raw strings.
    let skip_string = |i: &mut usize, line: &mut usize, hashes: usize, raw: bool| {
        *i += 1;
        while *i < c.len() {
            match c[*i] {
                '\\' if !raw => *i += 1,
                '\n' => *line += 1,
                '"' if c[*i + 1..].iter().take(hashes).filter(|h| **h == '#').count() == hashes => {
                    *i += 1 + hashes;
                    return;
                }
                _ => {}
            }
            *i += 1;
        }
    };
    while i < c.len() {
        let ch = c[i];
        let next = c.get(i + 1).copied().unwrap_or(' ');
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch == '/' && next == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && next == '*' {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    line += usize::from(c[i] == '\n');
                    i += 1;
                }
            }
        } else if ch == '"' {
            skip_string(&mut i, &mut line, 0, false);
        } else if ch == 'r' && (next == '"' || next == '#') && (i == 0 || !ident(c[i - 1])) {
            let hashes = c[i + 1..].iter().take_while(|h| **h == '#').count();
            if c.get(i + 1 + hashes) == Some(&'"') {
                i += 1 + hashes;
                skip_string(&mut i, &mut line, hashes, true);
            } else {
                out.push((Tok::Ident("r".into()), line));
                i += 1;
            }
        } else if ch == '\'' {
            // A character literal ('x', '\n', '\u{..}') or a lifetime ('a).
            if next == '\\' {
                i += 3;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
            }
        } else if ident(ch) {
            let start = i;
            while i < c.len() && ident(c[i]) {
                i += 1;
            }
            out.push((Tok::Ident(c[start..i].iter().collect()), line));
        } else if ch == ':' && next == ':' {
            out.push((Tok::PathSep, line));
            i += 2;
        } else {
            if !ch.is_whitespace() {
                out.push((Tok::Punct(ch), line));
            }
            i += 1;
        }
    }
    out
}

/// The module path of a source file below `src` (`lib.rs` is the root).
fn module_of(src: &Path, file: &Path) -> ModPath {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: ModPath = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
        parts.pop();
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Every path tree starting at token `i` (`a::b::{c, d::e}` gives a::b::c and a::b::d::e;
/// `self` in a group is the prefix itself).
fn path_trees(toks: &[(Tok, usize)], i: &mut usize, prefix: &ModPath, out: &mut Vec<ModPath>) {
    let mut path = prefix.clone();
    loop {
        match toks.get(*i).map(|t| &t.0) {
            Some(Tok::Ident(s)) if s == "self" && !prefix.is_empty() && path.len() == prefix.len() => *i += 1,
            Some(Tok::Ident(s)) => {
                path.push(s.clone());
                *i += 1;
            }
            Some(Tok::Punct('{')) => {
                *i += 1;
                while let Some(t) = toks.get(*i) {
                    match t.0 {
                        Tok::Punct('}') => {
                            *i += 1;
                            return;
                        }
                        Tok::Punct(',') => *i += 1,
                        _ => {
                            let before = *i;
                            path_trees(toks, i, &path, out);
                            // `as` renames and `*` end a subtree without being part of it.
                            while !matches!(toks.get(*i).map(|t| &t.0), None | Some(Tok::Punct(',' | '}'))) {
                                *i += 1;
                            }
                            if *i == before {
                                *i += 1;
                            }
                        }
                    }
                }
                return;
            }
            _ => break,
        }
        if toks.get(*i).map(|t| &t.0) != Some(&Tok::PathSep) {
            break;
        }
        *i += 1;
    }
    out.push(path);
}

/// Where a path written in module `at` lands: the longest module prefix it names.
fn resolve(modules: &BTreeSet<ModPath>, at: &ModPath, path: &[String]) -> Option<ModPath> {
    let (mut here, rest) = match path.first().map(String::as_str) {
        Some("crate") => (Vec::new(), &path[1..]),
        Some("self") => (at.clone(), &path[1..]),
        Some("super") => (at.clone(), path),
        Some(first) if modules.contains(&[at.as_slice(), &[first.to_string()]].concat()) => (at.clone(), path),
        _ => return None,
    };
    for seg in rest {
        if seg == "super" {
            here.pop()?;
            continue;
        }
        let mut deeper = here.clone();
        deeper.push(seg.clone());
        if !modules.contains(&deeper) {
            break;
        }
        here = deeper;
    }
    Some(here)
}

/// Edges (from, to) with the places (file:line) that make them.
type Graph = BTreeMap<(ModPath, ModPath), Vec<String>>;

fn use_graph(src: &Path) -> Graph {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    files.retain(|f| f.file_name().is_none_or(|n| n != "main.rs") || f.parent() != Some(src));
    let sources: Vec<(PathBuf, ModPath, Tokens)> =
        files.iter().map(|f| (f.clone(), module_of(src, f), tokenize(&std::fs::read_to_string(f).unwrap()))).collect();
    // Every module, the inline ones included (`mod name {`).
    let mut modules: BTreeSet<ModPath> = BTreeSet::new();
    let mut scopes: Vec<Vec<(usize, ModPath)>> = Vec::new();
    for (_, module, toks) in &sources {
        modules.insert(module.clone());
        // (token index where the module's body starts, its path), innermost last.
        let mut opened: Vec<(usize, ModPath)> = Vec::new();
        let mut stack: Vec<(usize, ModPath)> = vec![(0, module.clone())];
        let mut depth = 0usize;
        for (k, (t, _)) in toks.iter().enumerate() {
            match t {
                Tok::Ident(m) if m == "mod" => {
                    if let (Some((Tok::Ident(name), _)), Some((Tok::Punct('{'), _))) = (toks.get(k + 1), toks.get(k + 2)) {
                        let mut p = stack.last().unwrap().1.clone();
                        p.push(name.clone());
                        modules.insert(p.clone());
                        opened.push((k + 2, p.clone()));
                        stack.push((depth + 1, p));
                    }
                }
                Tok::Punct('{') => depth += 1,
                Tok::Punct('}') => {
                    if stack.len() > 1 && stack.last().unwrap().0 == depth {
                        stack.pop();
                        opened.push((k, stack.last().unwrap().1.clone()));
                    }
                    depth = depth.saturating_sub(1);
                }
                _ => {}
            }
        }
        scopes.push(opened);
    }
    let mut graph = Graph::new();
    for ((file, module, toks), opened) in sources.iter().zip(&scopes) {
        let mut at = module.clone();
        let mut next_scope = 0;
        let mut i = 0;
        while i < toks.len() {
            while next_scope < opened.len() && opened[next_scope].0 <= i {
                at = opened[next_scope].1.clone();
                next_scope += 1;
            }
            let starts_path = matches!(&toks[i].0, Tok::Ident(_))
                && toks.get(i + 1).map(|t| &t.0) == Some(&Tok::PathSep)
                && (i == 0 || toks[i - 1].0 != Tok::PathSep);
            if !starts_path {
                i += 1;
                continue;
            }
            let line = toks[i].1;
            let mut paths = Vec::new();
            let start = i;
            path_trees(toks, &mut i, &Vec::new(), &mut paths);
            i = i.max(start + 1);
            for p in paths {
                if let Some(to) = resolve(&modules, &at, &p) {
                    if to != at {
                        let place = format!("{}:{line}", file.strip_prefix(src).unwrap().display());
                        graph.entry((at.clone(), to)).or_default().push(place);
                    }
                }
            }
        }
    }
    graph
}

/// The strongly connected components with more than one module (Tarjan).
fn cycles(graph: &Graph) -> Vec<Vec<ModPath>> {
    let nodes: BTreeSet<&ModPath> = graph.keys().flat_map(|(a, b)| [a, b]).collect();
    let index_of: BTreeMap<&ModPath, usize> = nodes.iter().enumerate().map(|(i, n)| (*n, i)).collect();
    let nodes: Vec<&ModPath> = nodes.into_iter().collect();
    let mut succ = vec![Vec::new(); nodes.len()];
    for (a, b) in graph.keys() {
        succ[index_of[a]].push(index_of[b]);
    }
    struct State {
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on_stack: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        out: Vec<Vec<usize>>,
    }
    fn visit(v: usize, succ: &[Vec<usize>], s: &mut State) {
        s.index[v] = Some(s.next);
        s.low[v] = s.next;
        s.next += 1;
        s.stack.push(v);
        s.on_stack[v] = true;
        for &w in &succ[v] {
            match s.index[w] {
                None => {
                    visit(w, succ, s);
                    s.low[v] = s.low[v].min(s.low[w]);
                }
                Some(iw) if s.on_stack[w] => s.low[v] = s.low[v].min(iw),
                _ => {}
            }
        }
        if Some(s.low[v]) == s.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack[w] = false;
                comp.push(w);
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                s.out.push(comp);
            }
        }
    }
    let n = nodes.len();
    let mut s = State { index: vec![None; n], low: vec![0; n], on_stack: vec![false; n], stack: Vec::new(), next: 0, out: Vec::new() };
    for v in 0..n {
        if s.index[v].is_none() {
            visit(v, &succ, &mut s);
        }
    }
    s.out.into_iter().map(|c| c.into_iter().map(|i| nodes[i].clone()).collect()).collect()
}

fn name(m: &ModPath) -> String {
    if m.is_empty() {
        "crate".into()
    } else {
        m.join("::")
    }
}

#[test]
fn no_module_uses_itself_through_others() {
    let mut report = String::new();
    for dir in CRATES {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
        let graph = use_graph(&src);
        assert!(graph.len() > 8, "{dir}: only {} edges found: the reader is broken", graph.len());
        for comp in cycles(&graph) {
            report += &format!("{dir}: a cycle among {}:\n", comp.iter().map(name).collect::<Vec<_>>().join(", "));
            for ((a, b), places) in &graph {
                if comp.contains(a) && comp.contains(b) {
                    report += &format!("  {} -> {} at {}\n", name(a), name(b), places.join(", "));
                }
            }
        }
    }
    assert!(report.is_empty(), "module cycles (break each by moving the shared pieces into a module of their own):\n{report}");
}

/// The reader itself, on a source with every construct it must see through.
#[test]
fn the_reader_finds_uses_and_skips_comments_and_strings() {
    let src = r##"
        use super::a::{self, b::{C, D as E}, *};
        // use crate::commented;
        /* use crate::block /* nested */ */
        fn f<'x>() -> char { let _ = "crate::in_string"; let _ = r#"super::raw"#; crate::c::g(); '\'' }
        mod tests { use super::*; }
    "##;
    let toks = tokenize(src);
    let mut paths = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        if matches!(&toks[i].0, Tok::Ident(s) if s == "super" || s == "crate") {
            path_trees(&toks, &mut i, &Vec::new(), &mut paths);
        } else {
            i += 1;
        }
    }
    let joined: Vec<String> = paths.iter().map(|p| p.join("::")).collect();
    assert_eq!(joined, ["super::a", "super::a::b::C", "super::a::b::D", "super::a", "crate::c::g", "super"]);
    assert_eq!(toks.iter().filter(|t| t.0 == Tok::Ident("commented".into()) || t.0 == Tok::Ident("raw".into())).count(), 0);
    let modules: BTreeSet<ModPath> = [vec![], vec!["a".into()], vec!["a".into(), "b".into()], vec!["c".into()]].into_iter().collect();
    let at: ModPath = vec!["a".into(), "b".into()];
    assert_eq!(resolve(&modules, &at, &["super".into(), "X".into()]), Some(vec!["a".into()]));
    assert_eq!(resolve(&modules, &at, &["crate".into(), "c".into(), "g".into()]), Some(vec!["c".into()]));
    assert_eq!(resolve(&modules, &vec![], &["a".into(), "b".into(), "Y".into()]), Some(at.clone()));
    assert_eq!(resolve(&modules, &at, &["nalgebra".into(), "DMatrix".into()]), None);
}
