//! A mission's own tree run on worlds made from its own: the world file without its
//! `people:`, and people an evaluation writes for each episode. What `arbor eval
//! corridor_greeter` and `arbor eval safe_arm` run their episodes with.

use runtime::run::RunOptions;

use super::{prepare, Mission, MissionEnd, MissionError, MissionOptions, Setup, Trace};
use crate::report::Style;

#[derive(Debug, thiserror::Error)]
pub enum EpisodeError {
    #[error("at least one episode is needed")]
    NoEpisodes,
    #[error("cannot write the episode's files: {0}")]
    Scratch(std::io::Error),
    #[error(transparent)]
    Mission(#[from] MissionError),
    #[error("the mission's own world has no `people:` section to replace")]
    NoPeople,
}

/// The tree in a scratch folder, and the world's text up to its people.
pub struct Generated {
    scratch: tempfile::TempDir,
    without_people: String,
}

impl Generated {
    /// The mission of `tree` and `world` (their texts), ready for `episodes` episodes.
    pub fn new(tree: &str, world: &str, episodes: usize) -> Result<Generated, EpisodeError> {
        Generated::with_files(&[("mission.tree", tree)], world, episodes)
    }

    /// The mission of several files (`mission.yaml` and the trees it names, or
    /// `mission.tree` and what it imports: names and texts) on `world`.
    pub fn with_files(files: &[(&str, &str)], world: &str, episodes: usize) -> Result<Generated, EpisodeError> {
        if episodes == 0 {
            return Err(EpisodeError::NoEpisodes);
        }
        let without_people =
            world.split("\npeople:").next().filter(|w| w.len() < world.len()).ok_or(EpisodeError::NoPeople)?;
        let scratch = tempfile::tempdir().map_err(EpisodeError::Scratch)?;
        for (name, text) in files {
            std::fs::write(scratch.path().join(name), text).map_err(EpisodeError::Scratch)?;
        }
        Ok(Generated { scratch, without_people: without_people.to_owned() })
    }

    /// One episode with `people` (the lines under `people:`), seeded by `seed`, until the
    /// tree ends or `run` stops it: the trace as `arbor run` prints it.
    pub fn run(&self, people: &str, seed: u64, run: RunOptions) -> Result<String, EpisodeError> {
        Ok(self.run_to_end(people, seed, run, None)?.0)
    }

    /// [`Generated::run`], with the face database at `faces` used in place when given,
    /// and how the run ended (the world's recording, for where everyone was).
    pub fn run_to_end(
        &self,
        people: &str,
        seed: u64,
        run: RunOptions,
        faces: Option<&std::path::Path>,
    ) -> Result<(String, MissionEnd), EpisodeError> {
        self.run_world(self.scratch.path().join("world.yaml"), people, Some(seed), run, faces)
    }

    /// [`Generated::run_to_end`] with a world file of its own (`slot`), so that episodes
    /// may run at once on several threads.
    /// `seed: None` runs with the world's own seed.
    pub fn run_in_slot(
        &self,
        slot: usize,
        people: &str,
        seed: Option<u64>,
        run: RunOptions,
    ) -> Result<(String, MissionEnd), EpisodeError> {
        let folder = self.scratch.path().join(format!("episode_{slot}"));
        std::fs::create_dir_all(&folder).map_err(EpisodeError::Scratch)?;
        let ended = self.run_world(folder.join("world.yaml"), people, seed, run, None);
        // a failed removal only leaves a file in the scratch folder, which goes with it
        let _ = std::fs::remove_dir_all(&folder);
        ended
    }

    fn run_world(
        &self,
        path: std::path::PathBuf,
        people: &str,
        seed: Option<u64>,
        run: RunOptions,
        faces: Option<&std::path::Path>,
    ) -> Result<(String, MissionEnd), EpisodeError> {
        std::fs::write(&path, format!("{}\npeople:\n{people}", self.without_people)).map_err(EpisodeError::Scratch)?;
        let Some(mission) = Mission::find(self.scratch.path(), Some(&path))? else {
            return Err(EpisodeError::NoPeople);
        };
        let setup = Setup { seed, faces: faces.map(std::path::Path::to_path_buf), intents: None, mocks: None };
        let prepared = prepare(&mission, &setup, Style::PLAIN)?;
        let options = MissionOptions { run, seed: setup.seed, trace: Trace::Text };
        let mut trace = String::new();
        let end = prepared.run(&options, |lines| trace.push_str(lines));
        Ok((trace, end))
    }
}
