//! The references of every file of a [`Tree`]: which module files its paths name, and
//! the paths that break rules D (naming the crate root) and E (an inline path).
//!
//! A path is a reference when it starts with `crate`, `super` (repeatable), `self`, or
//! the name of a child module of the module it is written in (2018 relative paths);
//! `$crate` in a macro body counts as `crate` but is not an inline path (a macro needs
//! it). It resolves to the deepest module its segments walk through; the rest names an
//! item. Paths are read from
//! - `use` items: each leaf of the tree (a glob `a::b::*` names `a::b`),
//! - the tokens of every other item, macro invocations and attributes included: a
//!   sequence `start :: ident (:: ident)*` whose `start` is not preceded by `::` or `.`;
//!   the visibility `pub(..)` is skipped; a `use` item inside a body is read as a `use`
//!   tree but still counts as an inline path (it is not in the file's `use` header),
//! - the strings of `#[serde(with | deserialize_with | serialize_with | default = "..")]`.

use std::collections::{BTreeMap, BTreeSet};

use proc_macro2::{Delimiter, Spacing, TokenStream, TokenTree};
use quote::ToTokens;
use syn::{Item, UseTree};

use super::model::{Edge, FileId, Finding, ModId, ROOT, Rule, Tree};
use super::tree::unraw;

/// What [`collect`] found.
#[derive(Debug, Default)]
pub(crate) struct Refs {
    /// References between two different files, neither of them the root as target.
    pub(crate) edges: Vec<Edge>,
    /// References from a non-root file that resolve to the root file (rule D).
    pub(crate) to_root: Vec<Edge>,
    /// Rule E findings.
    pub(crate) inline: Vec<Finding>,
}

/// The references of every file of `tree`, sorted by file and line.
pub(crate) fn collect(tree: &Tree) -> Refs {
    let mut c = Collector {
        tree,
        file: ROOT,
        edges: BTreeMap::new(),
        inline: BTreeMap::new(),
    };
    for (id, file) in tree.files.iter().enumerate() {
        c.file = id;
        c.items(file.module, &file.syntax.items);
    }
    let mut refs = Refs::default();
    for ((from, to, line), names) in c.edges {
        let edge = Edge {
            from,
            to,
            line,
            names: names.into_iter().collect(),
        };
        if to == ROOT {
            refs.to_root.push(edge);
        } else {
            refs.edges.push(edge);
        }
    }
    for ((file, line), names) in c.inline {
        let names: Vec<String> = names.into_iter().collect();
        let (what, them) = if names.len() == 1 {
            ("an inline path", "it")
        } else {
            ("inline paths", "them")
        };
        refs.inline.push(Finding {
            rule: Rule::E,
            file: tree.files[file].display.clone(),
            line,
            message: format!(
                "{what} outside the use header: {}; move {them} into the file's use header",
                names.join(", ")
            ),
        });
    }
    refs
}

/// Where a path was read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Origin {
    /// A leaf of an item-level `use` tree.
    Use,
    /// A leaf of a `use` item inside a body.
    BodyUse,
    /// Tokens of an item.
    Code,
    /// A serde attribute's string.
    Serde,
}

/// The walk over one file at a time.
struct Collector<'t> {
    tree: &'t Tree,
    /// The file being read.
    file: FileId,
    /// (from, to, line) → paths as written.
    edges: BTreeMap<(FileId, FileId, usize), BTreeSet<String>>,
    /// (file, line) → rule E labels.
    inline: BTreeMap<(FileId, usize), BTreeSet<String>>,
}

impl Collector<'_> {
    /// Read `items` of module `module`.
    fn items(&mut self, module: ModId, items: &[Item]) {
        for item in items {
            match item {
                Item::Use(u) if u.leading_colon.is_none() => {
                    self.use_tree(module, &u.tree, &mut Vec::new(), Origin::Use);
                }
                Item::Use(_) => {}
                Item::Mod(m) => {
                    if let Some((_, content)) = &m.content {
                        let name = unraw(&m.ident.to_string());
                        if let Some(&child) = self.tree.modules[module].children.get(&name) {
                            self.items(child, content);
                        }
                    }
                }
                other => self.tokens(module, other.to_token_stream(), false),
            }
        }
    }

    /// Read the leaves of a `use` tree below `prefix`.
    fn use_tree(
        &mut self,
        module: ModId,
        tree: &UseTree,
        prefix: &mut Vec<String>,
        origin: Origin,
    ) {
        let (name, span, glob) = match tree {
            UseTree::Path(p) => {
                prefix.push(unraw(&p.ident.to_string()));
                self.use_tree(module, &p.tree, prefix, origin);
                prefix.pop();
                return;
            }
            UseTree::Group(g) => {
                for t in &g.items {
                    self.use_tree(module, t, prefix, origin);
                }
                return;
            }
            UseTree::Name(n) => (unraw(&n.ident.to_string()), n.ident.span(), false),
            UseTree::Rename(r) => (unraw(&r.ident.to_string()), r.ident.span(), false),
            UseTree::Glob(g) => ("*".to_owned(), g.star_token.spans[0], true),
        };
        let mut segments = prefix.clone();
        if !glob && name != "self" {
            segments.push(name);
        }
        if segments.is_empty() {
            return;
        }
        let mut text = segments.join("::");
        if glob {
            text.push_str("::*");
        }
        self.record(module, &segments, text, span.start().line, origin, false);
    }

    /// Resolve `segments` written in module `module` and note the reference.
    fn record(
        &mut self,
        module: ModId,
        segments: &[String],
        text: String,
        line: usize,
        origin: Origin,
        dollar_crate: bool,
    ) {
        let Some(target) = resolve(self.tree, module, segments) else {
            return;
        };
        let keyword = matches!(segments[0].as_str(), "crate" | "super" | "self") && !dollar_crate;
        if keyword && origin != Origin::Use {
            let label = match origin {
                Origin::Serde => format!("`{text}` (a serde attribute's string)"),
                Origin::BodyUse => format!("`use {text}` (inside a body)"),
                _ => format!("`{text}`"),
            };
            self.inline
                .entry((self.file, line))
                .or_default()
                .insert(label);
        }
        let to = self.tree.modules[target].file;
        if to == self.file {
            return;
        }
        self.edges
            .entry((self.file, to, line))
            .or_default()
            .insert(text);
    }

    /// Read the paths in `stream`; `in_attr`: inside an attribute's brackets.
    fn tokens(&mut self, module: ModId, stream: TokenStream, in_attr: bool) {
        let toks: Vec<TokenTree> = stream.into_iter().collect();
        let mut i = 0;
        while i < toks.len() {
            let id = match &toks[i] {
                TokenTree::Group(g) => {
                    let attr = g.delimiter() == Delimiter::Bracket && opens_attribute(&toks, i);
                    self.tokens(module, g.stream(), in_attr || attr);
                    i += 1;
                    continue;
                }
                TokenTree::Ident(id) => id,
                _ => {
                    i += 1;
                    continue;
                }
            };
            let word = unraw(&id.to_string());
            let paren_next = matches!(toks.get(i + 1),
                Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Parenthesis);
            if word == "pub" && paren_next {
                i += 2;
                continue;
            }
            if word == "serde" && in_attr && paren_next {
                if let Some(TokenTree::Group(g)) = toks.get(i + 1) {
                    self.serde(module, g.stream());
                }
                i += 2;
                continue;
            }
            if word == "use"
                && !in_attr
                && let Some(end) = self.body_use(module, &toks, i)
            {
                i = end;
                continue;
            }
            let after_sep_or_dot = (i >= 2 && is_path_sep(&toks, i - 2))
                || (i >= 1 && matches!(&toks[i - 1], TokenTree::Punct(p) if p.as_char() == '.'));
            if !after_sep_or_dot && is_path_sep(&toks, i + 1) && self.starts_path(module, &word) {
                let dollar = word == "crate"
                    && i >= 1
                    && matches!(&toks[i - 1], TokenTree::Punct(p) if p.as_char() == '$');
                let mut segments = vec![word];
                let mut j = i + 1;
                while is_path_sep(&toks, j) {
                    match toks.get(j + 2) {
                        Some(TokenTree::Ident(next)) => {
                            segments.push(unraw(&next.to_string()));
                            j += 3;
                        }
                        _ => break,
                    }
                }
                let text = segments.join("::");
                let line = id.span().start().line;
                self.record(module, &segments, text, line, Origin::Code, dollar);
                i = j;
                continue;
            }
            i += 1;
        }
    }

    /// Whether `word` can start a path of interest in module `module`.
    fn starts_path(&self, module: ModId, word: &str) -> bool {
        matches!(word, "crate" | "super" | "self")
            || self.tree.modules[module].children.contains_key(word)
    }

    /// A `use` item at `toks[at]` inside a body: read its tree and return the index
    /// after its `;`, or `None` if the tokens do not parse as one (a macro body).
    fn body_use(&mut self, module: ModId, toks: &[TokenTree], at: usize) -> Option<usize> {
        let end = (at + 1..toks.len())
            .find(|&k| matches!(&toks[k], TokenTree::Punct(p) if p.as_char() == ';'))?;
        let stream: TokenStream = toks[at + 1..end].iter().cloned().collect();
        let tree: UseTree = syn::parse2(stream).ok()?;
        self.use_tree(module, &tree, &mut Vec::new(), Origin::BodyUse);
        Some(end + 1)
    }

    /// The function and module paths in a `serde(..)` attribute's arguments.
    fn serde(&mut self, module: ModId, stream: TokenStream) {
        let toks: Vec<TokenTree> = stream.into_iter().collect();
        for w in toks.windows(3) {
            let (TokenTree::Ident(key), TokenTree::Punct(eq), TokenTree::Literal(lit)) =
                (&w[0], &w[1], &w[2])
            else {
                continue;
            };
            let key = key.to_string();
            if eq.as_char() != '='
                || !matches!(
                    key.as_str(),
                    "with" | "deserialize_with" | "serialize_with" | "default"
                )
            {
                continue;
            }
            let Ok(s) = syn::parse2::<syn::LitStr>(TokenTree::Literal(lit.clone()).into()) else {
                continue;
            };
            let Ok(path) = syn::parse_str::<syn::Path>(&s.value()) else {
                continue;
            };
            if path.leading_colon.is_some() {
                continue;
            }
            let segments: Vec<String> = path
                .segments
                .iter()
                .map(|seg| unraw(&seg.ident.to_string()))
                .collect();
            let line = lit.span().start().line;
            self.record(module, &segments, s.value(), line, Origin::Serde, false);
        }
    }
}

/// Whether `toks[i]` (a bracket group) is an attribute's: after `#` or `#!`.
fn opens_attribute(toks: &[TokenTree], i: usize) -> bool {
    let punct = |k: usize, c: char| matches!(&toks[k], TokenTree::Punct(p) if p.as_char() == c);
    (i >= 1 && punct(i - 1, '#')) || (i >= 2 && punct(i - 1, '!') && punct(i - 2, '#'))
}

/// Whether `toks[i]`, `toks[i + 1]` are `::`.
fn is_path_sep(toks: &[TokenTree], i: usize) -> bool {
    matches!(
        (toks.get(i), toks.get(i + 1)),
        (Some(TokenTree::Punct(a)), Some(TokenTree::Punct(b)))
            if a.as_char() == ':' && a.spacing() == Spacing::Joint && b.as_char() == ':'
    )
}

/// The deepest module that `segments`, written in module `module`, walk through; `None`
/// when the path does not start in this crate (an extern crate, std, a name in scope).
pub(crate) fn resolve(tree: &Tree, module: ModId, segments: &[String]) -> Option<ModId> {
    let first = segments.first()?;
    let (mut m, mut rest) = match first.as_str() {
        "crate" => (ROOT, &segments[1..]),
        "self" => (module, &segments[1..]),
        "super" => (module, segments),
        name if tree.modules[module].children.contains_key(name) => (module, segments),
        _ => return None,
    };
    while rest.first().map(String::as_str) == Some("super") {
        m = tree.modules[m].parent?;
        rest = &rest[1..];
    }
    for name in rest {
        match tree.modules[m].children.get(name) {
            Some(&child) => m = child,
            None => break,
        }
    }
    Some(m)
}
