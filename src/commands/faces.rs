//! `arbor faces list DB`, `arbor faces show DB NAME` and `arbor faces set DB NAME
//! attr=value…`: the people a face database knows, and their profiles edited.
//!
//! `set` checks every argument, and that the person is in the file, before anything is
//! written, and reports every problem at once; then it changes only the attributes named,
//! on the profile as the file holds it under the writers' lock (`FaceDb::update_profile`),
//! so that it never undoes a run that enrolled or edited meanwhile. A file that is not a
//! face database is refused and left as it is. Exit codes: 0 done, 2 anything refused.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use skills::faces::db::{FaceDb, FaceDbError, FaceEntry};
use skills::faces::profile::{Profile, ProfileError, ATTRIBUTES};

use super::Outcome;
use crate::error_report::error_report;
use crate::output::{eprint_str, print_str, shown};

/// What `arbor faces` takes as its subcommand.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum What {
    /// One line per person: name, samples, when enrolled, and the profile
    List(ListArgs),
    /// One person in full, one attribute a line
    Show(ShowArgs),
    /// Set attributes of a person's profile: `age=34 has_pets=yes`; `attr=unknown` forgets one
    ///
    /// The attributes are gender (female, male, other), age (0 to 120), robot_experience (1
    /// to 5), writing_hand (left, right) and has_pets (yes, no). Every argument is checked
    /// before anything is written: one bad argument and the file is left as it was.
    Set(SetArgs),
}

#[derive(Debug, Clone, clap::Args)]
pub struct ListArgs {
    /// The face database (a world's `faces:` file)
    #[arg(value_name = "DB")]
    pub db: PathBuf,
}

#[derive(Debug, Clone, clap::Args)]
pub struct ShowArgs {
    /// The face database (a world's `faces:` file)
    #[arg(value_name = "DB")]
    pub db: PathBuf,
    /// Who, as enrolled (case and outer spaces do not matter)
    pub name: String,
}

#[derive(Debug, Clone, clap::Args)]
pub struct SetArgs {
    /// The face database (a world's `faces:` file)
    #[arg(value_name = "DB")]
    pub db: PathBuf,
    /// Who, as enrolled (case and outer spaces do not matter)
    pub name: String,
    /// The changes, each `attribute=value`
    #[arg(value_name = "ATTR=VALUE", required = true)]
    pub changes: Vec<String>,
}

/// Why `arbor faces` did nothing.
#[derive(Debug, thiserror::Error)]
pub enum FacesError {
    /// A missing file opens as an empty database; saying so would hide a mistyped path.
    #[error("there is no face database at `{}`", shown(.0))]
    NoDatabase(PathBuf),
    #[error("{0}")]
    Database(#[from] FaceDbError),
    #[error("`{0}` is not `attribute=value`")]
    NotAChange(String),
    #[error("{0}")]
    Value(#[from] ProfileError),
    #[error("`{0}` is given more than once")]
    Twice(String),
}

impl FacesError {
    fn hint(&self) -> Option<String> {
        match self {
            FacesError::NoDatabase(_) => {
                Some("`enrol` makes the file when it first stores a face; check the path".to_string())
            }
            FacesError::Database(err) => err.hint(),
            FacesError::NotAChange(_) => {
                Some(format!("write each change as `age=34`; the attributes are {}", ATTRIBUTES.join(", ")))
            }
            FacesError::Value(err) => Some(err.hint()),
            FacesError::Twice(_) => Some("give each attribute once".to_string()),
        }
    }
}

pub fn run(what: &What) -> Outcome {
    let done = match what {
        What::List(args) => list(&args.db),
        What::Show(args) => show(&args.db, &args.name),
        What::Set(args) => set(args),
    };
    match done {
        Ok(text) => {
            print_str(&text);
            Outcome::Clean
        }
        Err(errors) => {
            let text: String = errors.iter().map(|err| error_report(err, err.hint().as_deref())).collect();
            eprint_str(&text);
            Outcome::Failed
        }
    }
}

fn open(path: &Path) -> Result<FaceDb, FacesError> {
    if !path.exists() {
        return Err(FacesError::NoDatabase(path.to_path_buf()));
    }
    Ok(FaceDb::open(path)?)
}

fn list(path: &Path) -> Result<String, Vec<FacesError>> {
    let db = open(path).map_err(|err| vec![err])?;
    if db.is_empty() {
        return Ok(format!("no one is in the face database `{}`\n", shown(path)));
    }
    let width = db.entries().iter().map(|e| e.name().chars().count()).max().unwrap_or(0);
    Ok(db.entries().iter().map(|e| line(e, width)).collect())
}

/// A person as `list` shows them: the name padded to `width`, then `attribute=value`s, the
/// words `set` takes.
fn line(entry: &FaceEntry, width: usize) -> String {
    let fields: Vec<String> = fields(entry).iter().skip(1).map(|(k, v)| format!("{k}={v}")).collect();
    format!("{:width$}  {}\n", entry.name(), fields.join(" "))
}

/// Everything shown of a person, in order; `unknown` for what is not known.
fn fields(entry: &FaceEntry) -> Vec<(&'static str, String)> {
    let enrolled_at = if entry.enrolled_at().is_empty() { "unknown" } else { entry.enrolled_at() };
    let mut fields = vec![
        ("name", entry.name().to_string()),
        ("samples", entry.samples().to_string()),
        ("enrolled_at", enrolled_at.to_string()),
    ];
    fields.extend(entry.profile().values());
    fields
}

fn show(path: &Path, name: &str) -> Result<String, Vec<FacesError>> {
    let db = open(path).map_err(|err| vec![err])?;
    let entry = db.get(name).ok_or_else(|| vec![FacesError::Database(db.unknown_name(name))])?;
    Ok(fields(entry).iter().map(|(k, v)| format!("{k}: {v}\n")).collect())
}

fn set(args: &SetArgs) -> Result<String, Vec<FacesError>> {
    let mut errors = Vec::new();
    let db = match open(&args.db) {
        Ok(db) => {
            if !db.contains_name(&args.name) {
                errors.push(FacesError::Database(db.unknown_name(&args.name)));
            }
            Some(db)
        }
        Err(err) => {
            errors.push(err);
            None
        }
    };
    let changes = changes(&args.changes, &mut errors);
    let Some(mut db) = db.filter(|_| errors.is_empty()) else { return Err(errors) };
    db.update_profile(&args.name, |profile| changes.iter().try_for_each(|(a, v)| profile.set(a, v)))
        .map_err(|err| vec![FacesError::from(err)])?;
    let entry = db.get(&args.name).ok_or_else(|| vec![FacesError::Database(db.unknown_name(&args.name))])?;
    Ok(line(entry, 0))
}

/// The changes as (attribute, value), each checked on its own: every bad one is in
/// `errors`.
fn changes<'a>(args: &'a [String], errors: &mut Vec<FacesError>) -> Vec<(&'a str, &'a str)> {
    let mut seen = BTreeSet::new();
    let mut changes = Vec::new();
    for arg in args {
        let Some((attribute, value)) = arg.split_once('=') else {
            errors.push(FacesError::NotAChange(arg.clone()));
            continue;
        };
        let attribute = attribute.trim();
        if let Err(err) = Profile::default().set(attribute, value) {
            errors.push(err.into());
        } else if !seen.insert(attribute) {
            errors.push(FacesError::Twice(attribute.to_string()));
        } else {
            changes.push((attribute, value));
        }
    }
    changes
}
