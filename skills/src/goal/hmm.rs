//! A discrete hidden Markov model: the forward filter with per-step scaling, Viterbi in
//! log space, and Baum–Welch over many sequences (../shared/REFERENCE.md G.2).
//!
//! `estimate_goal` (issue 21) will use it with the four intentions of a person in a room
//! as hidden states and the grid cell and heading sector of their track as observations.
//! Nothing here knows rooms or people: states and symbols are indices.

/// Why a model could not be built or trained.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HmmError {
    #[error("a model needs at least one state and one symbol")]
    Empty,
    #[error("{what} has {found} numbers, {expected} expected")]
    Shape { what: &'static str, found: usize, expected: usize },
    #[error("{what} row {row} is not a distribution (its numbers must be 0 or more and sum to 1)")]
    NotADistribution { what: &'static str, row: usize },
    #[error("symbol {symbol} is not below {symbols}")]
    UnknownSymbol { symbol: usize, symbols: usize },
    #[error("no observations to train on")]
    NoData,
}

/// A model of `states` hidden states emitting `symbols` symbols.
#[derive(Debug, Clone, PartialEq)]
pub struct Hmm {
    states: usize,
    symbols: usize,
    /// π: the first state's distribution.
    initial: Vec<f64>,
    /// A, row-major: transition[i * states + j] = P(next j | now i).
    transition: Vec<f64>,
    /// B, row-major: emission[i * symbols + k] = P(symbol k | state i).
    emission: Vec<f64>,
}

/// The online filter: the posterior over states given what was seen so far.
#[derive(Debug, Clone, PartialEq)]
pub struct Filter {
    belief: Vec<f64>,
    /// log P(observations so far), the sum of the scaling factors' logs.
    log_likelihood: f64,
    started: bool,
}

fn check_rows(values: &[f64], width: usize, what: &'static str) -> Result<(), HmmError> {
    for (row, chunk) in values.chunks(width).enumerate() {
        let sum: f64 = chunk.iter().sum();
        if chunk.iter().any(|p| !p.is_finite() || *p < 0.0) || (sum - 1.0).abs() > 1e-6 {
            return Err(HmmError::NotADistribution { what, row });
        }
    }
    Ok(())
}

impl Hmm {
    /// A model from its tables, each row a distribution.
    pub fn new(initial: Vec<f64>, transition: Vec<f64>, emission: Vec<f64>, symbols: usize) -> Result<Hmm, HmmError> {
        let states = initial.len();
        if states == 0 || symbols == 0 {
            return Err(HmmError::Empty);
        }
        for (what, found, expected) in [
            ("the transition table", transition.len(), states * states),
            ("the emission table", emission.len(), states * symbols),
        ] {
            if found != expected {
                return Err(HmmError::Shape { what, found, expected });
            }
        }
        check_rows(&initial, states, "the initial distribution")?;
        check_rows(&transition, states, "the transition table")?;
        check_rows(&emission, symbols, "the emission table")?;
        Ok(Hmm { states, symbols, initial, transition, emission })
    }

    /// Uniform start, `stay` on the diagonal and the rest shared, uniform emissions: where
    /// Baum–Welch starts when nothing is known but that states last.
    pub fn sticky(states: usize, symbols: usize, stay: f64) -> Result<Hmm, HmmError> {
        if states == 0 || symbols == 0 {
            return Err(HmmError::Empty);
        }
        let leave = if states > 1 { (1.0 - stay) / (states - 1) as f64 } else { 0.0 };
        let stay = if states > 1 { stay } else { 1.0 };
        let transition = (0..states * states).map(|n| if n / states == n % states { stay } else { leave }).collect();
        Hmm::new(vec![1.0 / states as f64; states], transition, vec![1.0 / symbols as f64; states * symbols], symbols)
    }

    pub fn states(&self) -> usize {
        self.states
    }

    pub fn symbols(&self) -> usize {
        self.symbols
    }

    pub fn initial(&self) -> &[f64] {
        &self.initial
    }

    /// P(next `j` | now `i`).
    pub fn transition(&self, i: usize, j: usize) -> f64 {
        self.transition[i * self.states + j]
    }

    /// P(symbol `k` | state `i`).
    pub fn emission(&self, i: usize, k: usize) -> f64 {
        self.emission[i * self.symbols + k]
    }

    /// The transition table A, row-major (`states` × `states`).
    pub fn transition_table(&self) -> &[f64] {
        &self.transition
    }

    /// The emission table B, row-major (`states` × `symbols`).
    pub fn emission_table(&self) -> &[f64] {
        &self.emission
    }

    fn check_symbol(&self, symbol: usize) -> Result<(), HmmError> {
        if symbol < self.symbols {
            Ok(())
        } else {
            Err(HmmError::UnknownSymbol { symbol, symbols: self.symbols })
        }
    }

    /// A filter that has seen nothing.
    pub fn filter(&self) -> Filter {
        Filter { belief: self.initial.clone(), log_likelihood: 0.0, started: false }
    }

    /// Scaled forward variables α̂ₜ (each row sums to 1) and the scaling factors cₜ, so
    /// that log P(o) = Σ log cₜ. An impossible sequence gives a factor of 0.
    fn forward(&self, observations: &[usize]) -> (Vec<f64>, Vec<f64>) {
        let n = self.states;
        let mut alpha = vec![0.0; observations.len() * n];
        let mut scale = vec![0.0; observations.len()];
        for (t, &o) in observations.iter().enumerate() {
            for j in 0..n {
                let prior = if t == 0 {
                    self.initial[j]
                } else {
                    (0..n).map(|i| alpha[(t - 1) * n + i] * self.transition(i, j)).sum()
                };
                alpha[t * n + j] = prior * self.emission(j, o);
            }
            let c: f64 = alpha[t * n..(t + 1) * n].iter().sum();
            scale[t] = c;
            if c > 0.0 {
                for a in &mut alpha[t * n..(t + 1) * n] {
                    *a /= c;
                }
            }
        }
        (alpha, scale)
    }

    /// log P(observations); −∞ when the model cannot emit them.
    pub fn log_likelihood(&self, observations: &[usize]) -> Result<f64, HmmError> {
        for &o in observations {
            self.check_symbol(o)?;
        }
        let (_, scale) = self.forward(observations);
        Ok(scale.iter().map(|c| c.ln()).sum())
    }

    /// The most likely state sequence (Viterbi, in logs), and its log probability.
    pub fn viterbi(&self, observations: &[usize]) -> Result<(Vec<usize>, f64), HmmError> {
        for &o in observations {
            self.check_symbol(o)?;
        }
        if observations.is_empty() {
            return Ok((Vec::new(), 0.0));
        }
        let n = self.states;
        let ln = |p: f64| if p > 0.0 { p.ln() } else { f64::NEG_INFINITY };
        let mut score: Vec<f64> = (0..n).map(|j| ln(self.initial[j]) + ln(self.emission(j, observations[0]))).collect();
        let mut back = vec![0usize; observations.len() * n];
        for (t, &o) in observations.iter().enumerate().skip(1) {
            let mut next = vec![f64::NEG_INFINITY; n];
            for j in 0..n {
                let (best, from) = (0..n)
                    .map(|i| (score[i] + ln(self.transition(i, j)), i))
                    .fold((f64::NEG_INFINITY, 0), |a, b| if b.0 > a.0 { b } else { a });
                next[j] = best + ln(self.emission(j, o));
                back[t * n + j] = from;
            }
            score = next;
        }
        let (best, mut state) =
            score.iter().enumerate().fold((f64::NEG_INFINITY, 0), |a, (j, s)| if *s > a.0 { (*s, j) } else { a });
        let mut path = vec![0; observations.len()];
        for t in (0..observations.len()).rev() {
            path[t] = state;
            state = back[t * n + state];
        }
        Ok((path, best))
    }

    /// Baum–Welch: `iterations` rounds of expected counts summed over all `sequences`,
    /// each emission kept at least `floor` (then renormalised) so that a symbol never seen
    /// in a state stays possible. Gives the log likelihood of the data after each round.
    pub fn train(&mut self, sequences: &[Vec<usize>], iterations: usize, floor: f64) -> Result<Vec<f64>, HmmError> {
        if sequences.iter().all(Vec::is_empty) {
            return Err(HmmError::NoData);
        }
        for &o in sequences.iter().flatten() {
            self.check_symbol(o)?;
        }
        let (n, m) = (self.states, self.symbols);
        let mut history = Vec::with_capacity(iterations);
        for _ in 0..iterations {
            let mut initial = vec![0.0; n];
            let mut transitions = vec![0.0; n * n];
            let mut emissions = vec![0.0; n * m];
            for observations in sequences.iter().filter(|s| !s.is_empty()) {
                let (alpha, scale) = self.forward(observations);
                if scale.iter().any(|c| *c <= 0.0) {
                    continue; // impossible under the current model: it teaches nothing
                }
                let steps = observations.len();
                // scaled backward variables, with the same factors
                let mut beta = vec![1.0; steps * n];
                for t in (0..steps - 1).rev() {
                    for i in 0..n {
                        beta[t * n + i] = (0..n)
                            .map(|j| {
                                self.transition(i, j) * self.emission(j, observations[t + 1]) * beta[(t + 1) * n + j]
                            })
                            .sum::<f64>()
                            / scale[t + 1];
                    }
                }
                for t in 0..steps {
                    for i in 0..n {
                        let gamma = alpha[t * n + i] * beta[t * n + i];
                        if t == 0 {
                            initial[i] += gamma;
                        }
                        emissions[i * m + observations[t]] += gamma;
                        if t + 1 < steps {
                            for j in 0..n {
                                transitions[i * n + j] += alpha[t * n + i]
                                    * self.transition(i, j)
                                    * self.emission(j, observations[t + 1])
                                    * beta[(t + 1) * n + j]
                                    / scale[t + 1];
                            }
                        }
                    }
                }
            }
            normalise_rows(&mut initial, n, 0.0);
            normalise_rows(&mut transitions, n, 0.0);
            normalise_rows(&mut emissions, m, floor);
            // a state never visited keeps its old rows
            for i in 0..n {
                if transitions[i * n..(i + 1) * n].iter().all(|p| p.is_nan()) {
                    transitions[i * n..(i + 1) * n].copy_from_slice(&self.transition[i * n..(i + 1) * n]);
                }
                if emissions[i * m..(i + 1) * m].iter().all(|p| p.is_nan()) {
                    emissions[i * m..(i + 1) * m].copy_from_slice(&self.emission[i * m..(i + 1) * m]);
                }
            }
            if initial.iter().all(|p| !p.is_nan()) {
                self.initial = initial;
            }
            self.transition = transitions;
            self.emission = emissions;
            let total: f64 =
                sequences.iter().map(|s| self.log_likelihood(s)).collect::<Result<Vec<_>, _>>()?.iter().sum();
            history.push(total);
        }
        Ok(history)
    }
}

/// Each row of `values` (`width` wide) floored at `floor` and divided by its sum; a row
/// of zeros (with no floor) becomes NaN, for the caller to replace.
pub(super) fn normalise_rows(values: &mut [f64], width: usize, floor: f64) {
    for row in values.chunks_mut(width) {
        for v in row.iter_mut() {
            *v = v.max(floor);
        }
        let sum: f64 = row.iter().sum();
        for v in row.iter_mut() {
            *v = if sum > 0.0 { *v / sum } else { f64::NAN };
        }
    }
}

impl Filter {
    /// Takes in one observation: P(state now | everything seen), by the forward step.
    pub fn observe(&mut self, model: &Hmm, symbol: usize) -> Result<&[f64], HmmError> {
        model.check_symbol(symbol)?;
        let n = model.states;
        let prior: Vec<f64> = if self.started {
            (0..n).map(|j| (0..n).map(|i| self.belief[i] * model.transition(i, j)).sum()).collect()
        } else {
            self.belief.clone()
        };
        let posterior: Vec<f64> = (0..n).map(|j| prior[j] * model.emission(j, symbol)).collect();
        let c: f64 = posterior.iter().sum();
        self.log_likelihood += c.ln();
        // an observation the model calls impossible leaves the belief where the prior was
        self.belief = if c > 0.0 { posterior.iter().map(|p| p / c).collect() } else { prior };
        self.started = true;
        Ok(&self.belief)
    }

    /// The current posterior over states.
    pub fn belief(&self) -> &[f64] {
        &self.belief
    }

    /// log P(everything seen so far).
    pub fn log_likelihood(&self) -> f64 {
        self.log_likelihood
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64Mcg;

    /// Two states that last, each preferring its own symbols.
    fn two_rooms() -> Hmm {
        Hmm::new(vec![0.6, 0.4], vec![0.9, 0.1, 0.2, 0.8], vec![0.7, 0.2, 0.1, 0.1, 0.3, 0.6], 3).expect("valid")
    }

    fn draw(model: &Hmm, steps: usize, rng: &mut Pcg64Mcg) -> (Vec<usize>, Vec<usize>) {
        let pick = |row: &[f64], rng: &mut Pcg64Mcg| {
            let u: f64 = rng.random();
            let mut seen = 0.0;
            row.iter()
                .position(|p| {
                    seen += p;
                    u < seen
                })
                .unwrap_or(row.len() - 1)
        };
        let (n, m) = (model.states, model.symbols);
        let mut state = pick(&model.initial, rng);
        let (mut states, mut symbols) = (Vec::new(), Vec::new());
        for _ in 0..steps {
            states.push(state);
            symbols.push(pick(&model.emission[state * m..(state + 1) * m], rng));
            state = pick(&model.transition[state * n..(state + 1) * n], rng);
        }
        (states, symbols)
    }

    /// log P(o) by summing over every state sequence: the definition, for short sequences.
    fn brute_force(model: &Hmm, observations: &[usize]) -> f64 {
        let n = model.states;
        let mut total = 0.0;
        for code in 0..n.pow(observations.len() as u32) {
            let path: Vec<usize> = (0..observations.len()).map(|t| code / n.pow(t as u32) % n).collect();
            let mut p = model.initial[path[0]] * model.emission(path[0], observations[0]);
            for t in 1..observations.len() {
                p *= model.transition(path[t - 1], path[t]) * model.emission(path[t], observations[t]);
            }
            total += p;
        }
        total.ln()
    }

    #[test]
    fn the_scaled_forward_pass_gives_the_likelihood_of_the_definition() {
        let model = two_rooms();
        let observations = [0, 0, 2, 1, 2, 2, 2];
        let forward = model.log_likelihood(&observations).unwrap();
        assert!((forward - brute_force(&model, &observations)).abs() < 1e-10);
        let mut filter = model.filter();
        for &o in &observations {
            let belief = filter.observe(&model, o).unwrap();
            assert!((belief.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        assert!((filter.log_likelihood() - forward).abs() < 1e-10);
        assert!(filter.belief()[1] > 0.5, "the last symbols belong to the second room: {:?}", filter.belief());
    }

    #[test]
    fn viterbi_finds_the_best_path_of_all() {
        let model = two_rooms();
        let observations = [0, 2, 2, 0, 2, 2];
        let (path, score) = model.viterbi(&observations).unwrap();
        let n = model.states;
        let mut best = f64::NEG_INFINITY;
        for code in 0..n.pow(observations.len() as u32) {
            let p: Vec<usize> = (0..observations.len()).map(|t| code / n.pow(t as u32) % n).collect();
            let mut s = (model.initial[p[0]] * model.emission(p[0], observations[0])).ln();
            for t in 1..observations.len() {
                s += (model.transition(p[t - 1], p[t]) * model.emission(p[t], observations[t])).ln();
            }
            best = best.max(s);
        }
        assert!((score - best).abs() < 1e-10, "{score} against {best}");
        assert_eq!(path.len(), observations.len());
    }

    #[test]
    fn baum_welch_recovers_a_model_from_its_samples_and_never_lowers_the_likelihood() {
        let truth = two_rooms();
        let mut rng = Pcg64Mcg::seed_from_u64(3);
        let sequences: Vec<Vec<usize>> = (0..200).map(|_| draw(&truth, 40, &mut rng).1).collect();
        // a start that tells the states apart a little, as a goal's cells would
        let mut model =
            Hmm::new(vec![0.5, 0.5], vec![0.8, 0.2, 0.2, 0.8], vec![0.5, 0.3, 0.2, 0.2, 0.3, 0.5], 3).unwrap();
        let history = model.train(&sequences, 40, 1e-6).unwrap();
        for pair in history.windows(2) {
            assert!(pair[1] >= pair[0] - 1e-6, "the likelihood fell: {pair:?}");
        }
        for i in 0..2 {
            for k in 0..3 {
                assert!(
                    (model.emission(i, k) - truth.emission(i, k)).abs() < 0.05,
                    "B[{i}][{k}] = {}",
                    model.emission(i, k)
                );
            }
            for j in 0..2 {
                assert!((model.transition(i, j) - truth.transition(i, j)).abs() < 0.05, "A[{i}][{j}]");
            }
        }
        // decoding the truth's own sequences finds their states far above chance
        let (states, symbols) = draw(&truth, 400, &mut rng);
        let (path, _) = model.viterbi(&symbols).unwrap();
        let right = path.iter().zip(&states).filter(|(a, b)| a == b).count();
        assert!(right as f64 / 400.0 > 0.8, "{right} of 400");
    }

    #[test]
    fn bad_tables_and_symbols_are_refused() {
        assert_eq!(Hmm::new(vec![], vec![], vec![], 1), Err(HmmError::Empty));
        assert!(matches!(Hmm::new(vec![1.0], vec![1.0], vec![0.5, 0.6], 2), Err(HmmError::NotADistribution { .. })));
        assert!(matches!(Hmm::new(vec![1.0], vec![1.0, 0.0], vec![1.0], 1), Err(HmmError::Shape { .. })));
        let model = two_rooms();
        assert_eq!(model.log_likelihood(&[3]), Err(HmmError::UnknownSymbol { symbol: 3, symbols: 3 }));
        assert!(model.clone().train(&[vec![]], 3, 0.0).is_err());
        let sticky = Hmm::sticky(4, 10, 0.9).unwrap();
        assert!((sticky.transition(0, 0) - 0.9).abs() < 1e-12 && (sticky.transition(0, 3) - 0.1 / 3.0).abs() < 1e-12);
    }
}
