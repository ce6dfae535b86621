//! The module tree of one crate root: parse each file with `syn`, remove its test code,
//! and follow its `mod x;` declarations to their files.
//!
//! File rules (Rust 2018): the root file, a `mod.rs` and a file loaded by `#[path]`
//! declare their children next to themselves (`dir/x.rs` or `dir/x/mod.rs`); any other
//! file `a.rs` declares them in `a/`. An inline `mod x { .. }` adds `x/` to that directory
//! for the declarations inside it. `#[path = "p"]` on `mod x;` is relative to the
//! declaring file's directory, or to the inline module's directory inside an inline
//! module.
//!
//! Test code is removed before anything else looks at a file: every item, impl or trait
//! item, statement (`let`, item or macro), match arm, field and variant that carries
//! `#[cfg(test)]` (or `#[cfg(all(test, ..))]`), and so every `#[cfg(test)] mod tests;`
//! with the files behind it (never opened), and a file whose inner attributes say
//! `#![cfg(test)]`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use syn::punctuated::Punctuated;
use syn::visit_mut::{self, VisitMut};
use syn::{Attribute, Expr, ImplItem, Item, Lit, Meta, TraitItem};

use super::model::{FileId, ModId, Module, ROOT, SourceFile, Tree};

/// The module tree from `root` (a lib or bin target's root file); `repo` is the
/// repository root the files are displayed relative to.
///
/// # Errors
/// A file that cannot be read or parsed, or a `mod x;` whose file is missing or
/// ambiguous, naming the file and line.
pub(crate) fn load(root: &Path, repo: &Path) -> Result<Tree> {
    let mut loader = Loader {
        repo,
        tree: Tree {
            modules: Vec::new(),
            files: Vec::new(),
        },
        seen: BTreeSet::new(),
    };
    let syntax = loader.parse(root)?;
    loader.tree.modules.push(Module {
        name: "crate".to_owned(),
        parent: None,
        children: BTreeMap::new(),
        file: ROOT,
    });
    loader.add_file(root, syntax, ROOT, None, 0, true)?;
    Ok(loader.tree)
}

/// The tree under construction.
struct Loader<'a> {
    repo: &'a Path,
    tree: Tree,
    /// Files already loaded (a `#[path]` loop would not end).
    seen: BTreeSet<PathBuf>,
}

impl Loader<'_> {
    /// `path` relative to the repository root, `/`-separated.
    fn display(&self, path: &Path) -> String {
        let rel = path.strip_prefix(self.repo).unwrap_or(path);
        let parts: Vec<String> = rel
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect();
        parts.join("/")
    }

    /// Read and parse `path`, test items removed.
    fn parse(&self, path: &Path) -> Result<syn::File> {
        let shown = self.display(path);
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {shown}"))?;
        let mut file = syn::parse_file(&text).map_err(|e| {
            let at = e.span().start();
            anyhow::anyhow!("{shown}:{}:{}: cannot parse: {e}", at.line, at.column + 1)
        })?;
        StripTests.visit_file_mut(&mut file);
        Ok(file)
    }

    /// Add the file of module `module` and follow its declarations. `owns_dir`: it
    /// declares its children next to itself (root, `mod.rs`, `#[path]`).
    fn add_file(
        &mut self,
        path: &Path,
        syntax: syn::File,
        module: ModId,
        parent: Option<FileId>,
        decl_line: usize,
        owns_dir: bool,
    ) -> Result<()> {
        let key = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        if !self.seen.insert(key) {
            bail!(
                "{}: the module tree loads this file twice",
                self.display(path)
            );
        }
        let id = self.tree.files.len();
        let items = syntax.items.clone();
        self.tree.files.push(SourceFile {
            display: self.display(path),
            module,
            parent,
            decl_line,
            syntax,
        });
        let here = path.parent().unwrap_or(Path::new("")).to_path_buf();
        let children_dir = if owns_dir {
            here.clone()
        } else {
            let stem = path.file_stem().unwrap_or_default();
            here.join(stem)
        };
        self.scan(id, module, &items, &here, &children_dir, false)
    }

    /// Follow the `mod` declarations among `items` of module `module` in file `file`.
    /// `here`: the file's directory; `dir`: where its (or the inline module's) children
    /// live; `inline`: `items` are inside an inline module.
    fn scan(
        &mut self,
        file: FileId,
        module: ModId,
        items: &[Item],
        here: &Path,
        dir: &Path,
        inline: bool,
    ) -> Result<()> {
        for item in items {
            let Item::Mod(m) = item else { continue };
            let name = unraw(&m.ident.to_string());
            let line = m.ident.span().start().line;
            let path_attr = path_attribute(&m.attrs);
            if let Some((_, content)) = &m.content {
                let child = self.add_module(&name, module, file);
                let child_dir = dir.join(path_attr.as_deref().unwrap_or(&name));
                self.scan(file, child, content, here, &child_dir, true)?;
                continue;
            }
            let shown = &self.tree.files[file].display;
            let (target, owns_dir) = match &path_attr {
                Some(p) => (if inline { dir } else { here }.join(p), true),
                None => {
                    let flat = dir.join(format!("{name}.rs"));
                    let nested = dir.join(&name).join("mod.rs");
                    match (flat.is_file(), nested.is_file()) {
                        (true, false) => (flat, false),
                        (false, true) => (nested, true),
                        (true, true) => bail!(
                            "{shown}:{line}: module `{name}`: both {} and {} exist",
                            self.display(&flat),
                            self.display(&nested)
                        ),
                        (false, false) => bail!(
                            "{shown}:{line}: module `{name}`: neither {} nor {} exists",
                            self.display(&flat),
                            self.display(&nested)
                        ),
                    }
                }
            };
            let syntax = self
                .parse(&target)
                .with_context(|| format!("{shown}:{line}: module `{name}`"))?;
            if is_test(&syntax.attrs) {
                continue;
            }
            let child = self.add_module(&name, module, self.tree.files.len());
            self.add_file(&target, syntax, child, Some(file), line, owns_dir)?;
        }
        Ok(())
    }

    /// A new child `name` of `parent`, held by file `file`.
    fn add_module(&mut self, name: &str, parent: ModId, file: FileId) -> ModId {
        let id = self.tree.modules.len();
        self.tree.modules.push(Module {
            name: name.to_owned(),
            parent: Some(parent),
            children: BTreeMap::new(),
            file,
        });
        self.tree.modules[parent]
            .children
            .insert(name.to_owned(), id);
        id
    }
}

/// `name` without a leading `r#`.
pub(crate) fn unraw(name: &str) -> String {
    name.strip_prefix("r#").unwrap_or(name).to_owned()
}

/// The string of a `#[path = "..."]` attribute.
fn path_attribute(attrs: &[Attribute]) -> Option<String> {
    attrs.iter().find_map(|a| match &a.meta {
        Meta::NameValue(nv) if nv.path.is_ident("path") => match &nv.value {
            Expr::Lit(e) => match &e.lit {
                Lit::Str(s) => Some(s.value()),
                _ => None,
            },
            _ => None,
        },
        _ => None,
    })
}

/// Whether `attrs` hold a `#[cfg(..)]` whose predicate requires `test`: `test` itself
/// or an `all(..)` with such a member.
pub(crate) fn is_test(attrs: &[Attribute]) -> bool {
    fn requires_test(meta: &Meta) -> bool {
        match meta {
            Meta::Path(p) => p.is_ident("test"),
            Meta::List(l) if l.path.is_ident("all") => l
                .parse_args_with(Punctuated::<Meta, syn::Token![,]>::parse_terminated)
                .is_ok_and(|members| members.iter().any(requires_test)),
            _ => false,
        }
    }
    attrs.iter().any(|a| {
        a.path().is_ident("cfg") && a.parse_args::<Meta>().is_ok_and(|m| requires_test(&m))
    })
}

/// The attributes of an item.
fn item_attrs(item: &Item) -> &[Attribute] {
    match item {
        Item::Const(i) => &i.attrs,
        Item::Enum(i) => &i.attrs,
        Item::ExternCrate(i) => &i.attrs,
        Item::Fn(i) => &i.attrs,
        Item::ForeignMod(i) => &i.attrs,
        Item::Impl(i) => &i.attrs,
        Item::Macro(i) => &i.attrs,
        Item::Mod(i) => &i.attrs,
        Item::Static(i) => &i.attrs,
        Item::Struct(i) => &i.attrs,
        Item::Trait(i) => &i.attrs,
        Item::TraitAlias(i) => &i.attrs,
        Item::Type(i) => &i.attrs,
        Item::Union(i) => &i.attrs,
        Item::Use(i) => &i.attrs,
        _ => &[],
    }
}

/// The attributes of an impl item.
fn impl_item_attrs(item: &ImplItem) -> &[Attribute] {
    match item {
        ImplItem::Const(i) => &i.attrs,
        ImplItem::Fn(i) => &i.attrs,
        ImplItem::Type(i) => &i.attrs,
        ImplItem::Macro(i) => &i.attrs,
        _ => &[],
    }
}

/// The attributes of a trait item.
fn trait_item_attrs(item: &TraitItem) -> &[Attribute] {
    match item {
        TraitItem::Const(i) => &i.attrs,
        TraitItem::Fn(i) => &i.attrs,
        TraitItem::Type(i) => &i.attrs,
        TraitItem::Macro(i) => &i.attrs,
        _ => &[],
    }
}

/// Removes everything that carries `#[cfg(test)]` (see the module docs).
struct StripTests;

impl VisitMut for StripTests {
    fn visit_file_mut(&mut self, file: &mut syn::File) {
        file.items.retain(|i| !is_test(item_attrs(i)));
        visit_mut::visit_file_mut(self, file);
    }

    fn visit_item_mod_mut(&mut self, m: &mut syn::ItemMod) {
        if let Some((_, items)) = &mut m.content {
            items.retain(|i| !is_test(item_attrs(i)));
        }
        visit_mut::visit_item_mod_mut(self, m);
    }

    fn visit_item_impl_mut(&mut self, i: &mut syn::ItemImpl) {
        i.items.retain(|it| !is_test(impl_item_attrs(it)));
        visit_mut::visit_item_impl_mut(self, i);
    }

    fn visit_item_trait_mut(&mut self, t: &mut syn::ItemTrait) {
        t.items.retain(|it| !is_test(trait_item_attrs(it)));
        visit_mut::visit_item_trait_mut(self, t);
    }

    fn visit_block_mut(&mut self, b: &mut syn::Block) {
        b.stmts.retain(|s| match s {
            syn::Stmt::Local(l) => !is_test(&l.attrs),
            syn::Stmt::Item(i) => !is_test(item_attrs(i)),
            syn::Stmt::Macro(m) => !is_test(&m.attrs),
            syn::Stmt::Expr(..) => true,
        });
        visit_mut::visit_block_mut(self, b);
    }

    fn visit_expr_match_mut(&mut self, m: &mut syn::ExprMatch) {
        m.arms.retain(|a| !is_test(&a.attrs));
        visit_mut::visit_expr_match_mut(self, m);
    }

    fn visit_fields_named_mut(&mut self, f: &mut syn::FieldsNamed) {
        f.named = std::mem::take(&mut f.named)
            .into_pairs()
            .filter(|p| !is_test(&p.value().attrs))
            .collect();
        visit_mut::visit_fields_named_mut(self, f);
    }

    fn visit_fields_unnamed_mut(&mut self, f: &mut syn::FieldsUnnamed) {
        f.unnamed = std::mem::take(&mut f.unnamed)
            .into_pairs()
            .filter(|p| !is_test(&p.value().attrs))
            .collect();
        visit_mut::visit_fields_unnamed_mut(self, f);
    }

    fn visit_item_enum_mut(&mut self, e: &mut syn::ItemEnum) {
        e.variants = std::mem::take(&mut e.variants)
            .into_pairs()
            .filter(|p| !is_test(&p.value().attrs))
            .collect();
        visit_mut::visit_item_enum_mut(self, e);
    }
}
