//! The data the stages of the layering check pass on: the module tree of one crate root
//! ([`Tree`]), the file-to-file references found in it ([`Edge`]), the layer declaration
//! ([`Layers`]) and the findings ([`Finding`]).
//!
//! **Architecture Invariant:** this module holds data only; it imports no other module of
//! the check.

use std::collections::BTreeMap;
use std::fmt;

/// Index of a module in [`Tree::modules`]; the crate root is [`ROOT`].
pub(crate) type ModId = usize;
/// Index of a file in [`Tree::files`]; the crate root file is [`ROOT`].
pub(crate) type FileId = usize;
/// The crate root: module 0 and file 0 of every [`Tree`].
pub(crate) const ROOT: usize = 0;

/// One module, with its own file (`mod x;`) or inline (`mod x { .. }`, part of the file
/// that holds it).
#[derive(Debug)]
pub(crate) struct Module {
    /// The module's name (`crate` for the root).
    pub(crate) name: String,
    /// The enclosing module; `None` for the root.
    pub(crate) parent: Option<ModId>,
    /// The non-test child modules declared in it, by name.
    pub(crate) children: BTreeMap<String, ModId>,
    /// The file that holds it.
    pub(crate) file: FileId,
}

/// One source file of the tree: the crate root or the file of a `mod x;` declaration.
pub(crate) struct SourceFile {
    /// The path relative to the repository root, with `/` separators (what findings print).
    pub(crate) display: String,
    /// The module whose file this is.
    pub(crate) module: ModId,
    /// The file holding the `mod` declaration; `None` for the root.
    pub(crate) parent: Option<FileId>,
    /// The line of that declaration (0 for the root).
    pub(crate) decl_line: usize,
    /// The parsed file, test items removed.
    pub(crate) syntax: syn::File,
}

/// The module tree of one crate root (a lib or bin target), test code excluded.
pub(crate) struct Tree {
    /// All modules, the root first, then in declaration order.
    pub(crate) modules: Vec<Module>,
    /// All files, the root first, then in declaration order.
    pub(crate) files: Vec<SourceFile>,
}

impl Tree {
    /// `a::b` of a module (`crate` for the root).
    pub(crate) fn module_path(&self, mut m: ModId) -> String {
        let mut names = Vec::new();
        while let Some(parent) = self.modules[m].parent {
            names.push(self.modules[m].name.as_str());
            m = parent;
        }
        if names.is_empty() {
            return "crate".to_owned();
        }
        names.reverse();
        names.join("::")
    }

    /// The file's module path (see [`Tree::module_path`]).
    pub(crate) fn file_module_path(&self, f: FileId) -> String {
        self.module_path(self.files[f].module)
    }

    /// The top-level module (a child of the root with its own file) whose subtree holds
    /// file `f`; `None` for the root file and files under an inline top-level module,
    /// which are part of the root file.
    pub(crate) fn top_level(&self, f: FileId) -> Option<ModId> {
        let mut m = self.files[f].module;
        loop {
            let parent = self.modules[m].parent?;
            if parent == ROOT {
                return (self.modules[m].file != ROOT).then_some(m);
            }
            m = parent;
        }
    }

    /// The child of file `ancestor` whose subtree holds file `f`, if `f` is a strict
    /// descendant of `ancestor`.
    pub(crate) fn child_towards(&self, ancestor: FileId, mut f: FileId) -> Option<FileId> {
        while let Some(parent) = self.files[f].parent {
            if parent == ancestor {
                return Some(f);
            }
            f = parent;
        }
        None
    }
}

/// The references of one line of file `from` that resolve to file `to`.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Edge {
    /// The referring file.
    pub(crate) from: FileId,
    /// The file the paths resolve to (the deepest module file they name).
    pub(crate) to: FileId,
    /// The line of `from` the paths are written on.
    pub(crate) line: usize,
    /// The paths as written (`crate::task::Task`, `super::*`), sorted.
    pub(crate) names: Vec<String>,
}

impl Edge {
    /// `` `a`, `b` `` of the names.
    pub(crate) fn names_list(&self) -> String {
        quoted_list(&self.names)
    }
}

/// `` `a`, `b` `` of `names`.
pub(crate) fn quoted_list(names: &[String]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    quoted.join(", ")
}

/// A crate's declared layers, bottom to top (`[package.metadata.layers] order`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Layers {
    /// Each layer's module names.
    pub(crate) order: Vec<Vec<String>>,
    /// The declaring manifest, repository-relative (where declaration errors point).
    pub(crate) manifest: String,
    /// The line of `[package.metadata.layers]` in it.
    pub(crate) line: usize,
}

impl Layers {
    /// `layer 2 (`model`)` or `layer 3 (`check`, `retime`)`, 1-based from the bottom.
    pub(crate) fn label(&self, i: usize) -> String {
        format!("layer {} ({})", i + 1, quoted_list(&self.order[i]))
    }
}

/// The rules of the check (see the module docs of `layers`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Rule {
    /// No cycle of files.
    A,
    /// The child subtrees of every module are acyclic.
    B,
    /// Layers: every top-level module in one declared layer, no upward import.
    C,
    /// No module names the crate root.
    D,
    /// No `crate::`, `super::` or `self::` path outside the `use` header.
    E,
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

/// One violation, printed as `crate: rule: file:line: message`.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Finding {
    /// The rule it breaks.
    pub(crate) rule: Rule,
    /// The repository-relative file it points at.
    pub(crate) file: String,
    /// The line in that file.
    pub(crate) line: usize,
    /// What is wrong and what to do.
    pub(crate) message: String,
}
