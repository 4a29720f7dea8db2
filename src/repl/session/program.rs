//! The session's program: the files loaded and the trees typed, checked and compiled
//! together, and `:check` and `:fmt` over them.

use std::path::Path;

use lang::ast::{Ident, Param, Value, ValueKind};
use lang::{CheckOptions, MemoryLoader, Project, Span};
use rhai::Dynamic;
use runtime::{CompileOptions, Status, TraceMode, Tree};

use super::{Active, Origin, Session, INPUT_FILE, INPUT_TREE};
use crate::fs_loader::FsLoader;
use crate::mission;
use crate::repl::input;
use crate::report::{self, Tally};

impl Session {
    /// The session's program: the loaded files and typed trees, and, with `typed`, nodes
    /// as the body of tree `_input` in an entry file that imports the rest.
    pub(super) fn project(&self, typed: Option<&str>) -> (Project, lang::FileId) {
        let mut memory = MemoryLoader::default();
        for (file, text) in &self.defs {
            memory.files.insert(file.clone(), text.clone());
        }
        let disk = FsLoader::new(&self.root).ok();
        let loader = SessionLoader { memory, disk };
        let mut project = Project::new(crate::output::shown(&self.root));
        let mut imports = self.files.clone();
        imports.extend(self.defs.iter().map(|(file, _)| file.clone()));
        let params = match typed {
            Some(_) => self.visible_vars().iter().filter_map(|(name, value)| parameter(name, value)).collect(),
            None => Vec::new(),
        };
        let entry = project.add_nodes(
            &loader,
            INPUT_FILE,
            // without nodes, the entry only imports; its tree must still check
            typed.unwrap_or("succeed"),
            INPUT_TREE,
            params,
            &imports,
        );
        (project, entry)
    }

    /// Loads a `.tree` file: checked, then its trees are callable.
    pub(super) fn load(&mut self, file: &Path) -> String {
        let rel = match self.relative(file) {
            Ok(rel) => rel,
            Err(why) => return why,
        };
        if self.files.contains(&rel) {
            return format!("{} is loaded already (`:reload` reads it again)\n", crate::output::shown(file));
        }
        self.files.push(rel.clone());
        let (report, errors) = self.check_program();
        if errors {
            self.files.retain(|f| *f != rel);
            return format!("{report}error: {} is not loaded\n", crate::output::shown(file));
        }
        let (project, _) = self.project(None);
        let trees: Vec<String> = project
            .files
            .iter()
            .filter(|f| f.path == rel)
            .flat_map(|f| f.ast.trees.iter().map(|t| t.name.name.clone()))
            .collect();
        format!("{report}loaded {}: {}\n", crate::output::shown(file), counted(trees.len(), "tree", &trees))
    }

    /// `file` as a path under the session's root.
    pub(super) fn relative(&self, file: &Path) -> Result<String, String> {
        let shown = crate::output::shown(file);
        let real = std::fs::canonicalize(file)
            .map_err(|e| format!("error: cannot read `{shown}`: {}\n", crate::fs_loader::describe_io_error(&e)))?;
        let root = std::fs::canonicalize(&self.root)
            .map_err(|e| format!("error: cannot read the folder `{}`: {e}\n", crate::output::shown(&self.root)))?;
        let rel = real.strip_prefix(&root).map_err(|_| {
            format!(
                "error: `{shown}` is outside the session's folder `{}`\n  = hint: open the REPL in a folder that holds it\n",
                crate::output::shown(&self.root)
            )
        })?;
        Ok(rel.to_string_lossy().replace('\\', "/"))
    }

    /// Checks the loaded files and typed trees: the rendered diagnostics, and whether
    /// there were errors.
    fn check_program(&self) -> (String, bool) {
        let (project, entry) = self.project(None);
        let mut diags = project.diagnostics.clone();
        diags.extend(lang::check(&project, entry, &self.registry, &CheckOptions { require_main: false }));
        lang::sort_diagnostics(&project, &mut diags);
        let mut tally = Tally::default();
        tally.add(&diags);
        let text = if diags.is_empty() { String::new() } else { report::render(&project.sources, &diags, self.style) };
        (text, tally.errors > 0)
    }

    /// A `tree name { … }` typed at the prompt: kept when the program still checks.
    pub(super) fn define(&mut self, text: &str) -> String {
        let (parsed, diags) = lang::parse(lang::FileId(0), text);
        if !diags.is_empty() {
            let mut sources = lang::Sources::default();
            sources.add(INPUT_FILE.to_owned(), text.to_owned());
            return report::render(&sources, &diags, self.style);
        }
        if !parsed.imports.is_empty() {
            return "error: type `:load FILE` to load a file; `import` belongs in files\n".to_owned();
        }
        let names: Vec<String> = parsed.trees.iter().map(|t| t.name.name.clone()).collect();
        // a tree typed again replaces the one typed before
        let before = self.defs.clone();
        self.defs
            .retain(|(_, def)| lang::parse(lang::FileId(0), def).0.trees.iter().all(|t| !names.contains(&t.name.name)));
        let file = format!("<tree {}>", names.join(", "));
        self.defs.push((file.clone(), text.trim().to_owned()));
        let (report, errors) = self.check_program();
        // the diagnostics of what was just typed point into it
        let report = report.replace(&Project::new(crate::output::shown(&self.root)).display_path(&file), INPUT_FILE);
        if errors {
            self.defs = before;
            return report;
        }
        format!("{report}defined {}\n", names.join(", "))
    }

    pub(super) fn reload(&mut self, out: &mut dyn FnMut(&str)) -> String {
        let (report, errors) = self.check_program();
        if errors {
            return format!("{report}error: the files have errors; the active tree is unchanged\n");
        }
        let mut text = format!("{report}reloaded {}\n", counted(self.files.len(), "file", &self.files));
        if let Some(origin) = self.active.as_ref().map(|a| a.origin.clone()) {
            if self.active.as_ref().is_some_and(|a| a.tree.status() == Status::Running) {
                text.push_str(&self.halt(out));
            }
            let (project, entry) = match &origin {
                Origin::Tree(_) => self.project(None),
                Origin::Typed { text, .. } => self.project(Some(text)),
            };
            let root = match &origin {
                Origin::Tree(name) => name.clone(),
                Origin::Typed { .. } => INPUT_TREE.to_owned(),
            };
            match self.compile(&project, entry, &root) {
                Ok(tree) => {
                    self.active = Some(Active { tree, origin });
                    text.push_str("the active tree is rebuilt from the new files, idle\n");
                }
                Err(report) => {
                    self.active = None;
                    text.push_str(&report);
                }
            }
        }
        text
    }

    pub(super) fn compile(&self, project: &Project, entry: lang::FileId, root: &str) -> Result<Tree, String> {
        let mut diags = project.diagnostics.clone();
        // after a syntax error, what the checker would add about the broken input is noise
        if !diags.iter().any(lang::Diagnostic::is_error) {
            diags.extend(lang::check(project, entry, &self.registry, &CheckOptions { require_main: false }));
        }
        diags.retain(lang::Diagnostic::is_error);
        lang::sort_diagnostics(project, &mut diags);
        if !diags.is_empty() {
            return Err(report::render(&project.sources, &diags, self.style));
        }
        let mut tree = runtime::compile_root(project, entry, root, &self.registry, &CompileOptions::default())
            .map_err(|diags| report::render(&project.sources, &diags, self.style))?;
        tree.set_trace(TraceMode::On);
        if let Some(world) = &self.world {
            let robot = mission::lock(&world.world);
            // the tree's clock starts now, so its `clock.hh_mm` is the world's time of day
            tree.set_start_of_day(robot.world().time_of_day() - self.now.as_secs_f64());
        }
        Ok(tree)
    }

    pub(super) fn check(&self) -> String {
        let (report, errors) = self.check_program();
        let count = self.files.len() + usize::from(!self.defs.is_empty());
        match (errors, report.is_empty()) {
            (false, true) => format!("ok: {} checked, no problems\n", counted(count, "file", &[])),
            (false, false) => format!("{report}ok: no errors\n"),
            (true, _) => report,
        }
    }

    /// The trees typed at the prompt and the last nodes typed, as a `.tree` file.
    pub(super) fn fmt(&self) -> String {
        let mut source = self.defs.iter().map(|(_, text)| text.as_str()).collect::<Vec<_>>().join("\n\n");
        if let Some(typed) = &self.last_typed {
            if !source.is_empty() {
                source.push_str("\n\n");
            }
            // the session's names it reads become parameters, their values the defaults
            let words: Vec<&str> = typed.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).collect();
            let params: Vec<String> = self
                .vars
                .iter()
                .filter(|(name, _)| words.contains(&name.as_str()))
                .filter_map(|(name, value)| Some(format!("{name} = {}", lang::fmt::value_text(&literal(value)?))))
                .collect();
            let params = if params.is_empty() { String::new() } else { format!("({})", params.join(", ")) };
            source.push_str(&format!("tree main{params} {{\n{typed}\n}}\n"));
        }
        if source.is_empty() {
            return "nothing typed yet: `:fmt` shows the trees and nodes typed here as a `.tree` file\n".to_owned();
        }
        match lang::fmt::format_source(&source) {
            Ok(text) => text,
            Err(diags) => {
                let mut sources = lang::Sources::default();
                sources.add(INPUT_FILE.to_owned(), source.clone());
                report::render(&sources, &diags, self.style)
            }
        }
    }
}

/// A session name as a parameter of the typed tree, its value the default; `None` for a
/// value the language cannot write.
fn parameter(name: &str, value: &Dynamic) -> Option<Param> {
    let none = Span::new(0, 0);
    Some(Param {
        name: Ident { name: name.to_owned(), span: none },
        ty: None,
        default: Some(literal(value)?),
        span: none,
    })
}

/// A value as the literal that writes it.
fn literal(value: &Dynamic) -> Option<Value> {
    let none = Span::new(0, 0);
    let kind = if let Some(i) = value.clone().try_cast::<i64>() {
        ValueKind::Int(i)
    } else if let Some(f) = value.clone().try_cast::<f64>() {
        ValueKind::Float(f)
    } else if let Some(b) = value.clone().try_cast::<bool>() {
        ValueKind::Bool(b)
    } else if value.is_string() {
        let text = value.clone().into_string().ok()?;
        ValueKind::Str(lang::ast::StringLit { parts: vec![lang::ast::StrPart::Text(text)], span: none })
    } else if value.is_array() {
        let items = value.clone().into_array().ok()?;
        ValueKind::List(items.iter().map(literal).collect::<Option<Vec<_>>>()?)
    } else if value.is_map() {
        let map = value.clone().try_cast::<rhai::Map>()?;
        let mut entries = Vec::new();
        for (key, item) in map {
            entries.push(lang::ast::MapEntry {
                key: key.to_string(),
                quoted: !input::is_identifier(&key),
                key_span: none,
                value: literal(&item)?,
            });
        }
        ValueKind::Map(entries)
    } else {
        return None;
    };
    Some(Value { kind, span: none })
}

/// Reads the typed trees from memory and files from disk.
struct SessionLoader {
    memory: MemoryLoader,
    disk: Option<FsLoader>,
}

impl lang::Loader for SessionLoader {
    fn read(&self, path: &str) -> Result<Vec<u8>, String> {
        match (self.memory.read(path), &self.disk) {
            (Ok(bytes), _) => Ok(bytes),
            (Err(_), Some(disk)) => disk.read(path),
            (Err(why), None) => Err(why),
        }
    }
}

/// `2 trees (greet, main)`, `1 file`, `no trees`.
fn counted(n: usize, word: &str, names: &[String]) -> String {
    let many = format!("{word}s");
    let words = match n {
        0 => format!("no {many}"),
        n => format!("{n} {}", stdx::suggest::plural(n, word, &many)),
    };
    if names.is_empty() {
        words
    } else {
        format!("{words} ({})", names.join(", "))
    }
}
