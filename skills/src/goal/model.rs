//! The goal model: one HMM whose hidden states are a person's intentions in a room, each
//! intention a block of phases, and whose symbols are their track's cell and heading.
//!
//! Each intention's block is trained on its own trajectories with Baum–Welch: a walk to a
//! goal as phases one after another (setting off, crossing the room, arriving and
//! standing), wandering as phases that may follow each other in any order. Starting from a
//! segmentation of every trajectory into equal phases gives Baum–Welch a start that already
//! means something. The blocks are then joined into one model in which a person changes
//! intention with a small probability each step, so that the forward filter answers
//! "P(intention | what was seen)" as the sum over the intention's phases, and Viterbi
//! the most likely intention at every step. The file is safetensors: the tables, and the
//! rest as JSON in its metadata.

use std::collections::HashMap;

use candle_core::{Device, Tensor};
use serde::{Deserialize, Serialize};

use super::hmm::{Filter, Hmm, HmmError};
use super::observation::Observation;

/// How the model is trained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Hidden states per place walked to.
    pub phases: usize,
    /// Hidden states of a wandering (they may follow each other in any order: walking,
    /// pausing, turning about the room).
    pub wander_phases: usize,
    /// Baum–Welch rounds per intention.
    pub iterations: usize,
    /// The least probability of any symbol in any phase, before renormalising.
    pub floor: f64,
    /// The share of each phase's emissions lent to the same heading in the four
    /// neighbouring cells after each round: a person seen one cell off the trained paths
    /// is still on their way.
    pub spread: f64,
    /// P(a person changes intention) per observation.
    pub switch: f64,
    /// Whether a symbol equal to the one before is left out: the model then reads the
    /// sequence of cells and headings a person goes through, not how long they take, so
    /// that ten samples of one leg of a walk do not weigh as ten pieces of evidence.
    pub collapse_repeats: bool,
}

impl Default for Settings {
    fn default() -> Settings {
        // chosen on the validation trajectories: docs/SKILLS.md has the table
        Settings {
            phases: 2,
            wander_phases: 8,
            iterations: 15,
            floor: 1e-5,
            spread: 0.15,
            switch: 0.01,
            collapse_repeats: false,
        }
    }
}

/// One intention: its name and whether it is a place walked to or a wandering.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Intention {
    pub label: String,
    pub wanders: bool,
}

/// An intention as the model holds it: with its block's first state and size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Block {
    #[serde(flatten)]
    pub intention: Intention,
    pub phases: usize,
}

/// Why the model could not be built, trained or read.
#[derive(Debug, thiserror::Error)]
pub enum GoalModelError {
    #[error("{0}")]
    Hmm(#[from] HmmError),
    #[error("intention \"{0}\" has no trajectory to train on")]
    NoTrajectories(String),
    #[error("a model needs at least one intention and one phase each")]
    Empty,
    #[error("trajectory {index} is labelled {goal}, but there are {intentions} intentions")]
    UnknownGoal { index: usize, goal: usize, intentions: usize },
    #[error("the settings are out of range: {0}")]
    Settings(&'static str),
    #[error("not a goal model: {0}")]
    Format(String),
}

/// A trained goal model.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalModel {
    observation: Observation,
    intentions: Vec<Intention>,
    /// Each intention's number of phases, in order: its block of hidden states.
    phases: Vec<usize>,
    collapse_repeats: bool,
    hmm: Hmm,
}

/// The online filter over a person's symbols, with what it answers now.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalFilter {
    filter: Filter,
    last: Option<usize>,
    probabilities: Vec<f64>,
}

impl GoalFilter {
    /// P(intention | everything seen so far); the prior before anything.
    pub fn probabilities(&self) -> &[f64] {
        &self.probabilities
    }
}

/// What the file says besides its tables (its metadata, as JSON): the settings that made
/// the symbols and the intentions with their blocks.
#[derive(Serialize, Deserialize)]
struct Header {
    format: String,
    room: [f64; 2],
    cell: f64,
    sectors: usize,
    moving_above: f64,
    collapse_repeats: bool,
    intentions: Vec<Block>,
}

const FORMAT: &str = "arbor goal hmm 1";

/// The phases of one trajectory of `steps` observations, cut into `phases` equal parts.
fn segment(steps: usize, phases: usize, t: usize) -> usize {
    (t * phases / steps.max(1)).min(phases - 1)
}

/// Lends `spread` of each emission row's mass, symbol by symbol, to the same sector of the
/// four neighbouring cells (equally; at the room's edge what would leave stays).
fn spread_emissions(emission: &mut [f64], observation: &Observation, spread: f64) {
    if spread <= 0.0 {
        return;
    }
    let (columns, rows, sectors) = (observation.columns(), observation.rows(), observation.sectors + 1);
    let symbols = observation.symbols();
    for row in emission.chunks_mut(symbols) {
        let old = row.to_vec();
        for v in row.iter_mut() {
            *v *= 1.0 - spread;
        }
        for (symbol, &p) in old.iter().enumerate() {
            let (cell, sector) = (symbol / sectors, symbol % sectors);
            let (r, c) = ((cell / columns) as i64, (cell % columns) as i64);
            let share = p * spread / 4.0;
            for (dr, dc) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
                let (nr, nc) = (r + dr, c + dc);
                let target = if (0..rows as i64).contains(&nr) && (0..columns as i64).contains(&nc) {
                    (nr as usize * columns + nc as usize) * sectors + sector
                } else {
                    symbol
                };
                row[target] += share;
            }
        }
    }
}

/// Each row floored and made to sum to 1 (`hmm`'s normaliser, by value).
fn normalised(mut values: Vec<f64>, width: usize, floor: f64) -> Vec<f64> {
    super::hmm::normalise_rows(&mut values, width, floor);
    values
}

/// One intention's block, trained on its trajectories.
fn train_block(
    sequences: &[&Vec<usize>],
    observation: &Observation,
    wanders: bool,
    settings: &Settings,
) -> Result<Hmm, GoalModelError> {
    let k = if wanders { settings.wander_phases } else { settings.phases };
    let m = observation.symbols();
    // the segmentation's counts: where each phase is, and how long it lasts
    let mut emission = vec![0.0; k * m];
    let mut steps_in = vec![0.0; k];
    for sequence in sequences {
        for (t, &o) in sequence.iter().enumerate() {
            let phase = segment(sequence.len(), k, t);
            emission[phase * m + o] += 1.0;
            steps_in[phase] += 1.0;
        }
    }
    spread_emissions(&mut emission, observation, settings.spread);
    let emission = normalised(emission, m, settings.floor);
    let mut transition = vec![0.0; k * k];
    for i in 0..k {
        // a phase lasts as long as its share of the trajectories, on average
        let mean_length = (steps_in[i] / sequences.len() as f64).max(1.0);
        let stay = 1.0 - 1.0 / mean_length;
        if wanders || k == 1 {
            for j in 0..k {
                transition[i * k + j] = if i == j { stay } else { (1.0 - stay) / (k - 1).max(1) as f64 };
            }
        } else if i + 1 < k {
            transition[i * k + i] = stay;
            transition[i * k + i + 1] = 1.0 - stay;
        } else {
            transition[i * k + i] = 1.0; // standing at the goal lasts
        }
    }
    let transition = normalised(transition, k, 0.0);
    // trajectories are seen from their start, mostly; a little weight everywhere else, as a
    // track may begin mid-walk
    let initial = if wanders {
        vec![1.0 / k as f64; k]
    } else {
        normalised((0..k).map(|i| if i == 0 { 1.0 } else { 0.1 }).collect(), k, 0.0)
    };
    let mut hmm = Hmm::new(initial, transition, emission, m)?;
    let owned: Vec<Vec<usize>> = sequences.iter().map(|s| (*s).clone()).collect();
    for _ in 0..settings.iterations {
        hmm.train(&owned, 1, settings.floor)?;
        let mut emission = hmm.emission_table().to_vec();
        spread_emissions(&mut emission, observation, settings.spread);
        let emission = normalised(emission, m, settings.floor);
        hmm = Hmm::new(hmm.initial().to_vec(), hmm.transition_table().to_vec(), emission, m)?;
    }
    Ok(hmm)
}

impl GoalModel {
    /// Trains one block per intention on the trajectories labelled with it (`(goal,
    /// symbols)`, `goal` an index into `intentions`) and joins them.
    pub fn train(
        observation: Observation,
        intentions: Vec<Intention>,
        trajectories: &[(usize, Vec<usize>)],
        settings: &Settings,
    ) -> Result<GoalModel, GoalModelError> {
        if intentions.is_empty() || settings.phases == 0 || settings.wander_phases == 0 {
            return Err(GoalModelError::Empty);
        }
        if !(0.0..1.0).contains(&settings.switch) || intentions.len() == 1 && settings.switch > 0.0 {
            return Err(GoalModelError::Settings("switch must be at least 0 and below 1 (0 for one intention)"));
        }
        if !(0.0..=1.0).contains(&settings.spread) {
            return Err(GoalModelError::Settings("spread must be between 0 and 1"));
        }
        if !(0.0..1.0).contains(&settings.floor) {
            return Err(GoalModelError::Settings("floor must be at least 0 and below 1"));
        }
        for (index, (goal, _)) in trajectories.iter().enumerate() {
            if *goal >= intentions.len() {
                return Err(GoalModelError::UnknownGoal { index, goal: *goal, intentions: intentions.len() });
            }
        }
        let mut blocks = Vec::new();
        for (g, intention) in intentions.iter().enumerate() {
            let own: Vec<&Vec<usize>> =
                trajectories.iter().filter(|(goal, s)| *goal == g && !s.is_empty()).map(|(_, s)| s).collect();
            if own.is_empty() {
                return Err(GoalModelError::NoTrajectories(intention.label.clone()));
            }
            let own: Vec<Vec<usize>> =
                own.into_iter().map(|s| if settings.collapse_repeats { collapsed(s) } else { s.clone() }).collect();
            let own: Vec<&Vec<usize>> = own.iter().collect();
            blocks.push(train_block(&own, &observation, intention.wanders, settings)?);
        }
        let hmm = join(&blocks, settings.switch)?;
        let phases = blocks.iter().map(Hmm::states).collect();
        Ok(GoalModel { observation, intentions, phases, collapse_repeats: settings.collapse_repeats, hmm })
    }

    pub fn observation(&self) -> &Observation {
        &self.observation
    }

    pub fn intentions(&self) -> &[Intention] {
        &self.intentions
    }

    /// Each intention's number of hidden states.
    pub fn phases(&self) -> &[usize] {
        &self.phases
    }

    /// The intention of hidden state `state`.
    pub fn intention_of(&self, state: usize) -> usize {
        let mut first = 0;
        for (i, &k) in self.phases.iter().enumerate() {
            if state < first + k {
                return i;
            }
            first += k;
        }
        self.phases.len().saturating_sub(1)
    }

    pub fn hmm(&self) -> &Hmm {
        &self.hmm
    }

    /// Where people with intention `intention` walk, as the model learned it: its states'
    /// emissions summed over headings, cell by cell, the states weighted equally.
    pub fn density(&self, intention: usize) -> super::elastic::Density {
        let o = &self.observation;
        let (cells, sectors) = (o.columns() * o.rows(), o.sectors + 1);
        let first: usize = self.phases[..intention.min(self.phases.len())].iter().sum();
        let count = self.phases.get(intention).copied().unwrap_or(0);
        let mut values = vec![0.0; cells];
        for state in first..first + count {
            for (symbol, &p) in
                self.hmm.emission_table()[state * o.symbols()..(state + 1) * o.symbols()].iter().enumerate()
            {
                values[symbol / sectors] += p;
            }
        }
        let total: f64 = values.iter().sum();
        if total > 0.0 {
            values.iter_mut().for_each(|v| *v /= total);
        }
        super::elastic::Density { columns: o.columns(), rows: o.rows(), cell: o.cell, values }
    }

    /// Sums a belief over the hidden states into one probability per intention.
    pub fn per_intention(&self, belief: &[f64]) -> Vec<f64> {
        let mut first = 0;
        self.phases
            .iter()
            .map(|&k| {
                let p = belief[first..first + k].iter().sum();
                first += k;
                p
            })
            .collect()
    }

    /// A filter that has seen nothing: feed it symbols with [`GoalModel::observe`].
    pub fn filter(&self) -> GoalFilter {
        GoalFilter { filter: self.hmm.filter(), last: None, probabilities: self.per_intention(self.hmm.initial()) }
    }

    /// Takes in one symbol (one equal to the last is left out when the model collapses
    /// repeats); P(intention | everything seen).
    pub fn observe<'f>(&self, filter: &'f mut GoalFilter, symbol: usize) -> Result<&'f [f64], GoalModelError> {
        if !(self.collapse_repeats && filter.last == Some(symbol)) {
            let belief = filter.filter.observe(&self.hmm, symbol)?;
            filter.probabilities = self.per_intention(belief);
            filter.last = Some(symbol);
        }
        Ok(&filter.probabilities)
    }

    /// P(intention | `symbols`), by the forward filter.
    pub fn probabilities(&self, symbols: &[usize]) -> Result<Vec<f64>, GoalModelError> {
        let mut filter = self.filter();
        for &symbol in symbols {
            self.observe(&mut filter, symbol)?;
        }
        Ok(filter.probabilities)
    }

    /// The most likely intention at every step the model reads (repeats left out when it
    /// collapses them), by Viterbi over the phases.
    pub fn path(&self, symbols: &[usize]) -> Result<Vec<usize>, GoalModelError> {
        let symbols = if self.collapse_repeats { collapsed(symbols) } else { symbols.to_vec() };
        if symbols.is_empty() {
            return Ok(Vec::new());
        }
        let (states, _) = self.hmm.viterbi(&symbols)?;
        Ok(states.into_iter().map(|s| self.intention_of(s)).collect())
    }

    /// The model as safetensors: the three tables as f32 tensors, the rest as JSON in the
    /// metadata under `goal`.
    pub fn to_bytes(&self) -> Result<Vec<u8>, GoalModelError> {
        let header = Header {
            format: FORMAT.into(),
            room: [self.observation.width, self.observation.depth],
            cell: self.observation.cell,
            sectors: self.observation.sectors,
            moving_above: self.observation.moving_above,
            collapse_repeats: self.collapse_repeats,
            intentions: self
                .intentions
                .iter()
                .zip(&self.phases)
                .map(|(intention, &phases)| Block { intention: intention.clone(), phases })
                .collect(),
        };
        let json = serde_json::to_string(&header).map_err(|e| GoalModelError::Format(e.to_string()))?;
        let (n, m) = (self.hmm.states(), self.hmm.symbols());
        let tensor = |values: &[f64], shape: &[usize]| {
            let values: Vec<f32> = values.iter().map(|&v| v as f32).collect();
            Tensor::from_vec(values, shape, &Device::Cpu).map_err(|e| GoalModelError::Format(e.to_string()))
        };
        let tensors = HashMap::from([
            ("initial".to_string(), tensor(self.hmm.initial(), &[n])?),
            ("transition".to_string(), tensor(self.hmm.transition_table(), &[n, n])?),
            ("emission".to_string(), tensor(self.hmm.emission_table(), &[n, m])?),
        ]);
        safetensors::serialize(&tensors, Some(HashMap::from([("goal".to_string(), json)])))
            .map_err(|e| GoalModelError::Format(e.to_string()))
    }

    /// A model from [`GoalModel::to_bytes`]'s bytes, every table checked (and each row
    /// renormalised, as f32 rounding leaves it a hair off 1).
    pub fn from_bytes(bytes: &[u8]) -> Result<GoalModel, GoalModelError> {
        let format = |e: &dyn std::fmt::Display| GoalModelError::Format(e.to_string());
        let (_, metadata) = safetensors::SafeTensors::read_metadata(bytes).map_err(|e| format(&e))?;
        let json = metadata
            .metadata()
            .as_ref()
            .and_then(|m| m.get("goal"))
            .ok_or_else(|| GoalModelError::Format("it has no `goal` metadata".into()))?;
        let header: Header = serde_json::from_str(json).map_err(|e| format(&e))?;
        if header.format != FORMAT {
            return Err(GoalModelError::Format(format!("its format is \"{}\", not \"{FORMAT}\"", header.format)));
        }
        let observation = Observation {
            width: header.room[0],
            depth: header.room[1],
            cell: header.cell,
            sectors: header.sectors,
            moving_above: header.moving_above,
        };
        observation.check().map_err(|e| format(&e))?;
        if header.intentions.is_empty() || header.intentions.iter().any(|b| b.phases == 0) {
            return Err(GoalModelError::Empty);
        }
        let tensors = candle_core::safetensors::load_buffer(bytes, &Device::Cpu).map_err(|e| format(&e))?;
        let table = |name: &str, width: usize| -> Result<Vec<f64>, GoalModelError> {
            let tensor =
                tensors.get(name).ok_or_else(|| GoalModelError::Format(format!("it has no `{name}` table")))?;
            let values: Vec<f32> = tensor.flatten_all().and_then(|t| t.to_vec1()).map_err(|e| format(&e))?;
            let values: Vec<f64> = values.into_iter().map(f64::from).collect();
            if width == 0 || !values.len().is_multiple_of(width) || values.iter().any(|v| !v.is_finite() || *v < 0.0) {
                return Err(GoalModelError::Format(format!("its `{name}` table is not rows of probabilities")));
            }
            Ok(normalised(values, width, 0.0))
        };
        let states: usize = header.intentions.iter().map(|b| b.phases).sum();
        let hmm = Hmm::new(
            table("initial", states)?,
            table("transition", states)?,
            table("emission", observation.symbols())?,
            observation.symbols(),
        )?;
        let phases = header.intentions.iter().map(|b| b.phases).collect();
        let intentions = header.intentions.into_iter().map(|b| b.intention).collect();
        Ok(GoalModel { observation, intentions, phases, collapse_repeats: header.collapse_repeats, hmm })
    }
}

/// `symbols` with each run of one symbol made one.
fn collapsed(symbols: &[usize]) -> Vec<usize> {
    let mut out = symbols.to_vec();
    out.dedup();
    out
}

/// The blocks as one model: within a block as trained, with P(stay in the intention)
/// `1 − switch`; a change of intention lands in any state of another, equally.
fn join(blocks: &[Hmm], switch: f64) -> Result<Hmm, HmmError> {
    let m = blocks[0].symbols();
    let firsts: Vec<usize> =
        blocks.iter().scan(0, |first, b| Some(std::mem::replace(first, *first + b.states()))).collect();
    let n: usize = blocks.iter().map(Hmm::states).sum();
    let g = blocks.len();
    let mut initial = Vec::with_capacity(n);
    let mut transition = vec![0.0; n * n];
    let mut emission = Vec::with_capacity(n * m);
    for (a, block) in blocks.iter().enumerate() {
        initial.extend(block.initial().iter().map(|p| p / g as f64));
        emission.extend_from_slice(block.emission_table());
        for i in 0..block.states() {
            let row = (firsts[a] + i) * n;
            for (b, other) in blocks.iter().enumerate() {
                for j in 0..other.states() {
                    transition[row + firsts[b] + j] = if a == b {
                        if g == 1 {
                            block.transition(i, j)
                        } else {
                            (1.0 - switch) * block.transition(i, j)
                        }
                    } else {
                        switch / ((g - 1) * other.states()) as f64
                    };
                }
            }
        }
    }
    Hmm::new(initial, transition, emission, m)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corridor() -> Observation {
        // a 4 × 1 m strip of four cells
        Observation { width: 4.0, depth: 1.0, cell: 1.0, sectors: 4, moving_above: 0.2 }
    }

    /// Walks along the strip: east to the far end and stand, or west and stand.
    fn walks() -> Vec<(usize, Vec<usize>)> {
        let o = corridor();
        let east: Vec<usize> = (0..4)
            .flat_map(|c| std::iter::repeat_n(o.symbol(c as f64 + 0.5, 0.5, (1.0, 0.0)).unwrap(), 3))
            .chain(std::iter::repeat_n(o.symbol(3.5, 0.5, (0.0, 0.0)).unwrap(), 4))
            .collect();
        let west: Vec<usize> = (0..4)
            .rev()
            .flat_map(|c| std::iter::repeat_n(o.symbol(c as f64 + 0.5, 0.5, (-1.0, 0.0)).unwrap(), 3))
            .chain(std::iter::repeat_n(o.symbol(0.5, 0.5, (0.0, 0.0)).unwrap(), 4))
            .collect();
        (0..5).flat_map(|_| [(0, east.clone()), (1, west.clone())]).collect()
    }

    fn intentions() -> Vec<Intention> {
        vec![Intention { label: "east".into(), wanders: false }, Intention { label: "west".into(), wanders: false }]
    }

    #[test]
    fn a_walk_is_told_by_its_heading_and_viterbi_names_it_throughout() {
        let model = GoalModel::train(corridor(), intentions(), &walks(), &Settings::default()).unwrap();
        let o = corridor();
        // in the middle cell: heading east says east, heading west says west
        let east = model.probabilities(&[o.symbol(1.5, 0.5, (1.0, 0.0)).unwrap()]).unwrap();
        let west = model.probabilities(&[o.symbol(1.5, 0.5, (-1.0, 0.0)).unwrap()]).unwrap();
        assert!(east[0] > 0.9 && west[1] > 0.9, "{east:?} {west:?}");
        assert!((east.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        let walk = &walks()[1].1;
        assert_eq!(model.path(walk).unwrap(), vec![1; walk.len()]);
    }

    #[test]
    fn spreading_lends_to_neighbours_and_keeps_each_row_a_distribution() {
        let o = corridor();
        let mut row = vec![0.0; o.symbols()];
        let at = o.symbol(1.5, 0.5, (1.0, 0.0)).unwrap();
        row[at] = 1.0;
        spread_emissions(&mut row, &o, 0.4);
        assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        let left = o.symbol(0.5, 0.5, (1.0, 0.0)).unwrap();
        let right = o.symbol(2.5, 0.5, (1.0, 0.0)).unwrap();
        assert!((row[left] - 0.1).abs() < 1e-12 && (row[right] - 0.1).abs() < 1e-12);
        // the two neighbours off the one-row strip give theirs back
        assert!((row[at] - 0.8).abs() < 1e-12);
    }

    #[test]
    fn the_model_survives_its_file_and_bad_files_are_refused() {
        let model = GoalModel::train(corridor(), intentions(), &walks(), &Settings::default()).unwrap();
        let again = GoalModel::from_bytes(&model.to_bytes().unwrap()).unwrap();
        assert_eq!(again.intentions(), model.intentions());
        assert_eq!(again.phases(), model.phases());
        // the tables went through f32
        for (a, b) in again.hmm().emission_table().iter().zip(model.hmm().emission_table()) {
            assert!((a - b).abs() < 1e-6, "{a} {b}");
        }
        let walk = &walks()[0].1;
        assert_eq!(again.path(walk).unwrap(), model.path(walk).unwrap());
        assert!(matches!(GoalModel::from_bytes(b"not a model"), Err(GoalModelError::Format(_))));
        let bytes = model.to_bytes().unwrap();
        let wrong = String::from_utf8_lossy(&bytes).replace(FORMAT, "arbor goal hmm 0");
        assert!(matches!(GoalModel::from_bytes(wrong.as_bytes()), Err(GoalModelError::Format(_))));
    }

    #[test]
    fn an_intention_without_trajectories_or_a_label_out_of_range_is_refused() {
        let only_east: Vec<_> = walks().into_iter().filter(|(g, _)| *g == 0).collect();
        let err = GoalModel::train(corridor(), intentions(), &only_east, &Settings::default()).unwrap_err();
        assert!(matches!(err, GoalModelError::NoTrajectories(ref l) if l == "west"), "{err}");
        let err = GoalModel::train(corridor(), intentions(), &[(2, vec![0])], &Settings::default()).unwrap_err();
        assert!(matches!(err, GoalModelError::UnknownGoal { goal: 2, .. }), "{err}");
    }
}
