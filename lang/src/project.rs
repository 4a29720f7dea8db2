//! Loads entry files and everything they import, through a [`Loader`], so that
//! this crate does no I/O of its own.
//!
//! Paths are relative to the project root, `/`-separated and normalised; an import
//! is resolved against the folder of the file that writes it and may not leave the
//! root. Each file is read and parsed once, however many files import it.

use std::collections::HashMap;

use crate::ast::{File, Span};
use crate::diag::{Diagnostic, FileId, Sources};
use crate::{parser, scan};

/// Reads files of a project by their root-relative path.
pub trait Loader {
    /// The bytes of the file at `path` (root-relative, `/`-separated), or why not.
    fn read(&self, path: &str) -> Result<Vec<u8>, String>;
}

/// A loader over files held in memory: for tests and the REPL.
#[derive(Debug, Clone, Default)]
pub struct MemoryLoader {
    pub files: HashMap<String, String>,
}

impl MemoryLoader {
    pub fn new<'a>(files: impl IntoIterator<Item = (&'a str, &'a str)>) -> MemoryLoader {
        MemoryLoader { files: files.into_iter().map(|(p, t)| (p.to_owned(), t.to_owned())).collect() }
    }
}

impl Loader for MemoryLoader {
    fn read(&self, path: &str) -> Result<Vec<u8>, String> {
        self.files.get(path).map(|t| t.clone().into_bytes()).ok_or_else(|| "no such file".to_owned())
    }
}

/// One parsed file of a project.
#[derive(Debug, Clone)]
pub struct ParsedFile {
    pub id: FileId,
    /// Root-relative path.
    pub path: String,
    pub ast: File,
    /// For each import of `ast.imports`, the file it names, when it could be loaded.
    pub imports: Vec<Option<FileId>>,
}

/// Every file loaded so far, with the diagnostics of loading and parsing them.
#[derive(Debug, Clone, Default)]
pub struct Project {
    /// How the root is shown in front of relative paths (`trees`); empty for none.
    pub display_root: String,
    pub sources: Sources,
    /// Indexed by `FileId`.
    pub files: Vec<ParsedFile>,
    pub diagnostics: Vec<Diagnostic>,
    by_path: HashMap<String, FileId>,
}

impl Project {
    pub fn new(display_root: impl Into<String>) -> Project {
        Project { display_root: display_root.into(), ..Project::default() }
    }

    pub fn file(&self, id: FileId) -> Option<&ParsedFile> {
        self.files.get(id.0 as usize)
    }

    /// The path shown for a root-relative path.
    pub fn display_path(&self, rel: &str) -> String {
        match self.display_root.trim_end_matches('/') {
            "" | "." => rel.to_owned(),
            root => format!("{root}/{rel}"),
        }
    }

    /// Loads a file given as text (the REPL, tests), and what it imports.
    pub fn add_text(&mut self, loader: &dyn Loader, rel_path: &str, text: &str) -> FileId {
        self.add_bytes(loader, rel_path, text.as_bytes())
    }

    /// Loads an entry file and, recursively, what it imports. An unreadable entry is
    /// an `Err` (an I/O problem, not a diagnostic).
    pub fn load_entry(&mut self, loader: &dyn Loader, rel_path: &str) -> Result<FileId, String> {
        let rel = normalize(rel_path).ok_or_else(|| format!("`{rel_path}` is outside the project root"))?;
        if let Some(&id) = self.by_path.get(&rel) {
            return Ok(id);
        }
        let bytes = loader.read(&rel)?;
        Ok(self.add_bytes(loader, &rel, &bytes))
    }

    /// Adds nodes typed without a tree around them (the REPL's input) as the body of a
    /// tree `tree` with `params`, in a file known and shown as `rel_path` (`<input>`).
    /// The file imports `imports` (root-relative paths), so the nodes may call their
    /// trees. Diagnostics point into `text`, as typed.
    pub fn add_nodes(
        &mut self,
        loader: &dyn Loader,
        rel_path: &str,
        text: &str,
        tree: &str,
        params: Vec<crate::ast::Param>,
        imports: &[String],
    ) -> FileId {
        use crate::ast::{Block, Ident, Import, ItemRef, TreeDef};
        let id = FileId(u32::try_from(self.files.len()).unwrap_or(u32::MAX));
        let added = self.sources.add(rel_path.to_owned(), text.to_owned());
        debug_assert_eq!(added, id);
        let (nodes, mut diags) = parser::parse_nodes(id, text);
        self.diagnostics.append(&mut diags);
        let whole = Span::new(0, text.len());
        let none = Span::new(0, 0);
        let mut ast = File::default();
        for path in imports {
            ast.order.push(ItemRef::Import(ast.imports.len()));
            ast.imports.push(Import { path: path.clone(), path_span: none, span: none });
        }
        ast.order.push(ItemRef::Tree(0));
        ast.trees.push(TreeDef {
            doc: Vec::new(),
            name: Ident { name: tree.to_owned(), span: none },
            params,
            body: Block { nodes, span: whole },
            span: whole,
        });
        self.by_path.insert(rel_path.to_owned(), id);
        self.files.push(ParsedFile { id, path: rel_path.to_owned(), ast, imports: Vec::new() });
        let mut resolved = Vec::with_capacity(imports.len());
        for path in imports {
            resolved.push(self.load_import(loader, id, rel_path, path, none));
        }
        self.files[id.0 as usize].imports = resolved;
        id
    }

    fn add_bytes(&mut self, loader: &dyn Loader, rel: &str, bytes: &[u8]) -> FileId {
        let id = FileId(u32::try_from(self.files.len()).unwrap_or(u32::MAX));
        let (text, bad_utf8) = scan::decode(id, bytes);
        let added = self.sources.add(self.display_path(rel), text.clone());
        debug_assert_eq!(added, id);
        let (ast, mut diags) = match bad_utf8 {
            Some(diag) => (File::default(), vec![diag]),
            None => parser::parse(id, &text),
        };
        self.diagnostics.append(&mut diags);
        self.by_path.insert(rel.to_owned(), id);
        self.files.push(ParsedFile { id, path: rel.to_owned(), ast, imports: Vec::new() });
        let imports: Vec<(String, Span)> =
            self.files[id.0 as usize].ast.imports.iter().map(|i| (i.path.clone(), i.path_span)).collect();
        let mut resolved = Vec::with_capacity(imports.len());
        for (path, span) in imports {
            resolved.push(self.load_import(loader, id, rel, &path, span));
        }
        self.files[id.0 as usize].imports = resolved;
        id
    }

    fn load_import(
        &mut self,
        loader: &dyn Loader,
        from: FileId,
        from_rel: &str,
        path: &str,
        span: Span,
    ) -> Option<FileId> {
        if path.starts_with('/') || path.contains('\\') || path.contains(':') {
            self.diagnostics.push(
                Diagnostic::error("import-path", from, span, format!("import path `{path}` must be relative"))
                    .with_hint("write a path relative to this file with `/` between folders, e.g. `lib/dialogue.tree`"),
            );
            return None;
        }
        let dir = from_rel.rsplit_once('/').map_or("", |(d, _)| d);
        let joined = if dir.is_empty() { path.to_owned() } else { format!("{dir}/{path}") };
        let Some(rel) = normalize(&joined) else {
            self.diagnostics.push(
                Diagnostic::error(
                    "import-outside-root",
                    from,
                    span,
                    format!("import `{path}` leaves the project root"),
                )
                .with_hint("imports stay inside the entry file's folder; pass `--root DIR` to widen it"),
            );
            return None;
        };
        if let Some(&id) = self.by_path.get(&rel) {
            return Some(id);
        }
        match loader.read(&rel) {
            Ok(bytes) => Some(self.add_bytes(loader, &rel, &bytes)),
            Err(why) => {
                self.diagnostics.push(
                    Diagnostic::error("import-missing", from, span, format!("cannot import `{path}`: {why}"))
                        .with_hint(format!("the path is resolved to `{}`", self.display_path(&rel))),
                );
                None
            }
        }
    }

    /// The files `entry` reaches through imports, `entry` first.
    pub fn reachable(&self, entry: FileId) -> Vec<FileId> {
        let mut seen = vec![entry];
        let mut i = 0;
        while i < seen.len() {
            if let Some(file) = self.file(seen[i]) {
                for &import in file.imports.iter().flatten() {
                    if !seen.contains(&import) {
                        seen.push(import);
                    }
                }
            }
            i += 1;
        }
        seen
    }
}

/// Normalises a relative path: drops `.` and empty parts, applies `..`. `None` when
/// it climbs above the root.
pub fn normalize(path: &str) -> Option<String> {
    let mut parts: Vec<&str> = Vec::new();
    for part in path.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop()?;
            }
            other => parts.push(other),
        }
    }
    Some(parts.join("/"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalizes_paths() {
        assert_eq!(normalize("a/./b/../c.tree").as_deref(), Some("a/c.tree"));
        assert_eq!(normalize("../x.tree"), None);
    }

    #[test]
    fn loads_imports_once_and_reports_missing_ones() {
        let loader = MemoryLoader::new([
            ("main.tree", "import \"lib/a.tree\"\nimport \"lib/a.tree\"\nimport \"nope.tree\"\ntree main { succeed }"),
            ("lib/a.tree", "import \"../main.tree\"\ntree a { succeed }"),
        ]);
        let mut project = Project::new("");
        let main = project.load_entry(&loader, "main.tree").expect("entry loads");
        assert_eq!(project.files.len(), 2);
        assert_eq!(project.reachable(main).len(), 2);
        let codes: Vec<_> = project.diagnostics.iter().map(|d| d.code).collect();
        assert_eq!(codes, ["import-missing"]);
    }
}
