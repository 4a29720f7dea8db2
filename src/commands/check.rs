//! `arbor check FILE|DIR...`: parses and checks programs, reports every diagnostic.
//!
//! Each FILE is a program of its own (the entry and what it imports); each `*.tree` file
//! under a DIR is an entry too. Entries that share a root share one [`lang::Project`], so a
//! file imported by several entries is read, parsed and reported once.

use std::fs;
use std::path::{Path, PathBuf};

use lang::{CheckOptions, Diagnostic, FileId, Project};

use super::Outcome;
use crate::fs_loader::{describe_io_error, FsLoader};
use crate::output::{eprint_str, print_str, shown};
use crate::report::{self, Style, Tally};
use crate::tree_files::{collect_inputs, report_io_error, Input};

/// Check `.tree` programs and report every mistake at once.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Files to check (each is an entry, with what it imports) or folders to search for
    /// `*.tree` files
    #[arg(required = true, value_name = "FILE|DIR")]
    pub paths: Vec<PathBuf>,

    /// The folder imports may not leave [default: the folder of each FILE, or the DIR itself]
    #[arg(long, value_name = "DIR")]
    pub root: Option<PathBuf>,

    /// How to print diagnostics: `human` on stderr, or `json`, one object per line on stdout
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,

    /// Check with these mock rules: the skills they declare (foreign leaves) are known
    #[arg(long, value_name = "RULES.yaml")]
    pub mock: Option<PathBuf>,
}

/// The output formats of `arbor check`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Source lines with markers and hints, on stderr.
    Human,
    /// One JSON object per diagnostic and line, on stdout.
    Json,
}

/// The entries of one project root.
struct Plan {
    /// Canonical: two spellings of a folder share a plan.
    root: PathBuf,
    /// The root as the user wrote it, shown in front of root-relative paths.
    root_shown: String,
    /// Root-relative path and the path as shown in I/O errors.
    entries: Vec<(String, PathBuf)>,
}

/// A checked project: its sources and sorted diagnostics.
pub struct Checked {
    pub project: Project,
    pub diagnostics: Vec<Diagnostic>,
}

pub fn run(args: &Args) -> Outcome {
    // the catalogue is what a run would have: every registered skill, and the mock rules'
    let mut registry = runtime::Registry::new();
    skills::register_all(&mut registry);
    if let Some(rules) = &args.mock {
        match crate::mock_rules::load(rules) {
            Ok(rules) => {
                registry.set_mocks(std::sync::Arc::new(runtime::mock::Mocks::new(rules)));
            }
            Err(err) => {
                eprint_str(&err.render());
                return Outcome::Failed;
            }
        }
    }
    let (inputs, all_read) = collect_inputs(&args.paths);
    let mut outcome = if all_read { Outcome::Clean } else { Outcome::Failed };
    let (plans, planned) = plan(&inputs, args.root.as_deref());
    outcome = outcome.and(planned);

    let style = Style::for_stderr();
    let mut tally = Tally::default();
    let mut stdout_open = true;
    for plan in &plans {
        let (checked, loaded) = check_plan(plan, &registry);
        outcome = outcome.and(loaded);
        let Some(checked) = checked else { continue };
        tally.files_checked += checked.project.files.len();
        tally.add(&checked.diagnostics);
        match args.format {
            Format::Human => eprint_str(&report::render(&checked.project.sources, &checked.diagnostics, style)),
            Format::Json => {
                if stdout_open {
                    stdout_open = print_str(&report::render_json(&checked.project.sources, &checked.diagnostics));
                }
            }
        }
    }
    if args.format == Format::Human && (tally.files_checked > 0 || outcome != Outcome::Failed) {
        eprint_str(&format!("{}\n", tally.summary()));
    }
    if tally.errors > 0 {
        outcome = outcome.and(Outcome::Errors);
    }
    outcome
}

/// Groups the inputs by project root and works out each entry's root-relative path.
fn plan(inputs: &[Input], root: Option<&Path>) -> (Vec<Plan>, Outcome) {
    let mut plans: Vec<Plan> = Vec::new();
    let mut outcome = Outcome::Clean;
    let forced_root = match root {
        None => None,
        Some(root) => match fs::canonicalize(root) {
            Ok(canonical) if canonical.is_dir() => Some((canonical, shown(root))),
            Ok(_) => {
                report_io_error(root, "it is not a folder");
                return (plans, Outcome::Failed);
            }
            Err(err) => {
                report_io_error(root, &describe_io_error(&err));
                return (plans, Outcome::Failed);
            }
        },
    };
    for input in inputs {
        let (base, files): (PathBuf, Vec<PathBuf>) = match input {
            Input::File(path) => (parent_of(path), vec![path.clone()]),
            Input::Dir(dir, found) => (dir.clone(), found.clone()),
        };
        let base_canonical = match fs::canonicalize(&base) {
            Ok(canonical) => canonical,
            Err(err) => {
                report_io_error(&base, &describe_io_error(&err));
                outcome = Outcome::Failed;
                continue;
            }
        };
        // Where the entries' folder lies under the root: nowhere when it is the root.
        let (root_canonical, root_shown, prefix) = match &forced_root {
            None => (base_canonical, shown(&base), String::new()),
            Some((root_canonical, root_shown)) => match base_canonical.strip_prefix(root_canonical) {
                Ok(rest) => (root_canonical.clone(), root_shown.clone(), slash_path(rest)),
                Err(_) => {
                    let what = match input {
                        Input::File(path) | Input::Dir(path, _) => path,
                    };
                    eprint_str(&format!(
                        "error: `{}` is not inside the root `{root_shown}`\n  = hint: pass a `--root` that contains every FILE and DIR, or none\n",
                        shown(what)
                    ));
                    outcome = Outcome::Failed;
                    continue;
                }
            },
        };
        let index = match plans.iter().position(|p| p.root == root_canonical) {
            Some(index) => index,
            None => {
                plans.push(Plan { root: root_canonical, root_shown, entries: Vec::new() });
                plans.len() - 1
            }
        };
        for file in files {
            let rest = match file.strip_prefix(&base) {
                Ok(rest) => slash_path(rest),
                Err(_) => file.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
            };
            let rel = if prefix.is_empty() { rest } else { format!("{prefix}/{rest}") };
            plans[index].entries.push((rel, file));
        }
    }
    (plans, outcome)
}

/// The folder of a file as written: `trees` for `trees/a.tree`, `.` for `a.tree`.
fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_owned(),
        Some(_) | None => PathBuf::from("."),
    }
}

/// A relative path with `/` between its parts.
fn slash_path(path: &Path) -> String {
    path.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
}

/// Loads and checks every entry of a plan. `None` when the root itself cannot be read.
fn check_plan(plan: &Plan, catalog: &dyn lang::catalog::Catalog) -> (Option<Checked>, Outcome) {
    let loader = match FsLoader::new(&plan.root) {
        Ok(loader) => loader,
        Err(err) => {
            report_io_error(Path::new(&plan.root_shown), &describe_io_error(&err));
            return (None, Outcome::Failed);
        }
    };
    let mut project = Project::new(plan.root_shown.clone());
    let mut outcome = Outcome::Clean;
    let mut entries: Vec<FileId> = Vec::new();
    for (rel, shown_path) in &plan.entries {
        match project.load_entry(&loader, rel) {
            Ok(id) => {
                if !entries.contains(&id) {
                    entries.push(id);
                }
            }
            Err(why) => {
                report_io_error(shown_path, &why);
                outcome = Outcome::Failed;
            }
        }
    }
    let diagnostics = check_entries_with(&project, &entries, &CheckOptions::default(), catalog);
    (Some(Checked { project, diagnostics }), outcome)
}

/// The load and parse diagnostics of `project` and the check diagnostics of each entry, sorted.
pub fn check_entries(project: &Project, entries: &[FileId], options: &CheckOptions) -> Vec<Diagnostic> {
    check_entries_with(project, entries, options, skills::catalog())
}

/// [`check_entries`] with the node kinds and skills of `catalog`.
pub fn check_entries_with(
    project: &Project,
    entries: &[FileId],
    options: &CheckOptions,
    catalog: &dyn lang::catalog::Catalog,
) -> Vec<Diagnostic> {
    let mut diagnostics = project.diagnostics.clone();
    for &entry in entries {
        diagnostics.extend(lang::check(project, entry, catalog, options));
    }
    lang::sort_diagnostics(project, &mut diagnostics);
    diagnostics
}

/// Loads `rel` under `root` as an entry and checks it: for `arbor tree` and the snapshot tests.
pub fn check_file(
    root: &Path,
    root_shown: &str,
    rel: &str,
    options: &CheckOptions,
) -> Result<(Checked, FileId), String> {
    let loader = FsLoader::new(root).map_err(|err| describe_io_error(&err))?;
    let mut project = Project::new(root_shown);
    let entry = project.load_entry(&loader, rel)?;
    let diagnostics = check_entries(&project, &[entry], options);
    Ok((Checked { project, diagnostics }, entry))
}
