//! `arbor train proxemics`: the original study's pipeline on the simulated study
//! (`crate::proxemics_data`).
//!
//! Each participant's hand raises from each angle are smoothed into a discomfort curve
//! (`skills::proxemics::kde`); the three networks (FF, GRU and LSTM cores) are each trained
//! `--repeats` times with different seeds on the 23 training participants, the validation
//! participant keeping each run's best epoch. The core with the lowest mean validation
//! error is the model `comfort_distance` uses, and its best run on validation is written.
//! `--held-out` also measures every run, and the two baselines, on the three held-out
//! participants (at the study's angles and at the angles it never recorded), prints the
//! comparison table, and with `--plots DIR` draws one held-out participant's curves and
//! their comfort map: a read of the test split, which `docs/SKILLS.md` logs.
//! Exit codes: 0 trained, 2 on errors.

#![allow(clippy::disallowed_methods, reason = "training times are reported to people; no tree sees them")]

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use skills::faces::profile::Profile;
use skills::motion::comfort_distance::comfortable_distance;
use skills::proxemics::network::{self, Core, Curve, ProxemicsError, ProxemicsNet, Settings};

use crate::error_report::error_report;
use crate::output::{eprint_str, print_str, shown};
use crate::picture::{self, Format, PictureError};
use crate::proxemics_data::{self, Study};
use crate::{plot, proxemics_plot};

/// Where the shipped weights live, from a checkout's root.
pub const SHIPPED: &str = "skills/models/proxemics.safetensors";

#[derive(Debug, Clone, clap::Args)]
pub struct ProxemicsArgs {
    /// The seed of the study (participants, approaches, split)
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// Runs of each network, each with its own seed
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,

    /// Epochs of each run; the best on validation is kept
    #[arg(long, default_value_t = 25)]
    pub epochs: usize,

    /// Only these cores (ff, gru, lstm; comma-separated) [default: all three]
    #[arg(long, value_delimiter = ',', value_parser = parse_core)]
    pub cores: Vec<Core>,

    /// Measure every run and the baselines on the held-out participants and print the
    /// table (a read of the test split)
    #[arg(long)]
    pub held_out: bool,

    /// With --held-out: write proxemics_cdfs.png and proxemics_comfort_map.png into this folder (docs/pictures for the docs)
    #[arg(long, value_name = "DIR", requires = "held_out")]
    pub plots: Option<PathBuf>,

    /// Where to write the chosen model [default: skills/models/proxemics.safetensors]
    #[arg(long, short = 'o', value_name = "FILE")]
    pub out: Option<PathBuf>,
}

pub fn parse_core(text: &str) -> Result<Core, String> {
    match text {
        "ff" => Ok(Core::Feedforward),
        "gru" => Ok(Core::Gru),
        "lstm" => Ok(Core::Lstm),
        _ => Err(format!("`{text}` is not one of ff, gru, lstm")),
    }
}

#[derive(Debug, thiserror::Error)]
pub enum TrainProxemicsError {
    #[error("a network failed: {0}")]
    Network(#[from] ProxemicsError),
    #[error("{0}")]
    Picture(#[from] PictureError),
    #[error("no folder `{0}` to write the model into; give `--out FILE`")]
    NoFolder(String),
    #[error("`--repeats` and `--epochs` must be at least 1")]
    TooFew,
}

pub fn run(args: &ProxemicsArgs) -> ExitCode {
    match train(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprint_str(&error_report(&err, None));
            ExitCode::from(2)
        }
    }
}

/// One trained run and what it scored.
struct Run {
    core: Core,
    seed: u64,
    net: ProxemicsNet,
    validation: f64,
    best_epoch: usize,
}

fn train(args: &ProxemicsArgs) -> Result<(), TrainProxemicsError> {
    if args.repeats == 0 || args.epochs == 0 {
        return Err(TrainProxemicsError::TooFew);
    }
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from(SHIPPED));
    let folder = out.parent().map(PathBuf::from).unwrap_or_default();
    if !folder.as_os_str().is_empty() && !folder.is_dir() {
        return Err(TrainProxemicsError::NoFolder(shown(&folder)));
    }
    if let Some(dir) = &args.plots {
        for name in ["proxemics_cdfs.png", "proxemics_comfort_map.png"] {
            picture::plot_destination(Some(&dir.join(name)))?;
        }
    }
    let started = Instant::now();
    let study = Study::generate(args.seed);
    let train_set = study.trials(&study.train);
    let validation = study.curves(&study.validation);
    print_str(&format!(
        "study: {} participants ({} training, {} validation, {} held out), {} approaches, {} samples (seed {})\n",
        study.participants.len(),
        study.train.len(),
        study.validation.len(),
        study.held_out.len(),
        study.smoothed.iter().map(|s| s.recordings.len()).sum::<usize>(),
        study.samples(),
        args.seed
    ));
    let cores = if args.cores.is_empty() { Core::ALL.to_vec() } else { args.cores.clone() };
    let mut runs = Vec::new();
    let bar = crate::output::progress(cores.len() * args.repeats * args.epochs, "epochs");
    for core in &cores {
        for repeat in 0..args.repeats {
            let seed = args.seed * 1000 + repeat as u64 + 1;
            let settings = Settings { core: *core, epochs: args.epochs, seed, ..Settings::default() };
            let run_started = Instant::now();
            let (net, scores) = network::train(&train_set, &validation, &settings, |_, _| bar.inc(1))?;
            let (validation, best_epoch) =
                scores
                    .iter()
                    .enumerate()
                    .fold((f64::MAX, 0), |(b, e), (i, s)| if *s < b { (*s, i + 1) } else { (b, e) });
            bar.suspend(|| {
                eprint_str(&format!(
                    "{} run {}: validation curve distance {validation:.3} at epoch {best_epoch} ({:.0} s)\n",
                    core.name(),
                    repeat + 1,
                    run_started.elapsed().as_secs_f64()
                ))
            });
            runs.push(Run { core: *core, seed, net, validation, best_epoch });
        }
    }
    bar.finish_and_clear();
    print_str("| network | validation curve distance, mean ± sd | best run | best epoch |\n|---|---:|---:|---:|\n");
    let mut chosen: Option<(Core, f64)> = None;
    for core in &cores {
        let scores: Vec<f64> = runs.iter().filter(|r| r.core == *core).map(|r| r.validation).collect();
        let (mean, sd) = mean_sd(&scores);
        if let Some(best) = best_run(&runs, *core) {
            print_str(&format!(
                "| {} | {mean:.3} ± {sd:.3} | {:.3} | {} |\n",
                core.name(),
                best.validation,
                best.best_epoch
            ));
        }
        if chosen.is_none_or(|(_, m)| mean < m) {
            chosen = Some((*core, mean));
        }
    }
    let Some((core, _)) = chosen else { return Err(TrainProxemicsError::TooFew) };
    let Some(best) = best_run(&runs, core) else { return Err(TrainProxemicsError::TooFew) };
    best.net.save(&out)?;
    print_str(&format!(
        "chose {} (lowest mean on validation), run seed {}; wrote {} ({:.0} s in all)\n",
        core.name(),
        best.seed,
        shown(&out),
        started.elapsed().as_secs_f64()
    ));
    if args.held_out {
        held_out_table(&study, &runs, &cores, args.seed)?;
        if let Some(dir) = &args.plots {
            let participant = study.held_out[0];
            let models: Vec<(&str, &ProxemicsNet)> =
                cores.iter().filter_map(|c| best_run(&runs, *c).map(|r| (c.name(), &r.net))).collect();
            let cdfs = proxemics_plot::CdfsPlot::new(&study.curves(&[participant]), &models, participant)?;
            plot::write(&dir.join("proxemics_cdfs.png"), &cdfs, Format::Png)?;
            let map = proxemics_plot::ComfortMapPlot::new(&best.net, &study.participants[participant].profile())?;
            plot::write(&dir.join("proxemics_comfort_map.png"), &map, Format::Png)?;
            print_str(&format!(
                "wrote {} and {}\n",
                shown(&dir.join("proxemics_cdfs.png")),
                shown(&dir.join("proxemics_comfort_map.png"))
            ));
        }
    }
    Ok(())
}

/// The run of `core` that did best on validation.
fn best_run(runs: &[Run], core: Core) -> Option<&Run> {
    runs.iter().filter(|r| r.core == core).min_by(|a, b| a.validation.total_cmp(&b.validation))
}

fn mean_sd(values: &[f64]) -> (f64, f64) {
    let n = values.len().max(1) as f64;
    let mean = values.iter().sum::<f64>() / n;
    let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    (mean, sd)
}

/// How a model answers for the table: a curve for each `(profile, angle)`.
type Answer<'a> = Box<dyn Fn(&[(Profile, f64)]) -> Result<Vec<Vec<f64>>, ProxemicsError> + 'a>;

/// The figures of one answer on curves: the mean curve distance, and the mean error of the
/// middle distance (m).
fn figures(
    answer: &Answer<'_>,
    curves: &[Curve],
    shown: impl Fn(&Profile) -> Profile,
) -> Result<(f64, f64), ProxemicsError> {
    let queries: Vec<(Profile, f64)> = curves.iter().map(|c| (shown(&c.profile), c.angle)).collect();
    let predicted = answer(&queries)?;
    let n = curves.len().max(1) as f64;
    let distance = predicted.iter().zip(curves).map(|(p, c)| network::curve_distance(p, &c.target)).sum::<f64>() / n;
    let middle = predicted
        .iter()
        .zip(curves)
        .map(|(p, c)| match (network::crossing(p, 0.5), network::crossing(&c.target, 0.5)) {
            (Some(a), Some(b)) => (a - b).abs(),
            _ => proxemics_data::GRID_SPAN.1 - proxemics_data::GRID_SPAN.0,
        })
        .sum::<f64>()
        / n;
    Ok((distance, middle))
}

/// The baselines: today's fixed formula as a curve (discomfort rising around its distance
/// as the training participants' own curves rise on average), and the mean of the training
/// participants' curves at the nearest recorded angle.
fn baselines(study: &Study) -> (Answer<'_>, Answer<'_>) {
    let training = study.curves(&study.train);
    // the training curves' mean 0.2–0.8 width, as a normal CDF's sd
    let widths: Vec<f64> = training
        .iter()
        .filter_map(|c| Some(network::crossing(&c.target, 0.2)? - network::crossing(&c.target, 0.8)?))
        .collect();
    let rise = mean_sd(&widths).0 / (2.0 * stdx::normal::quantile(0.8));
    let formula: Answer<'_> = Box::new(move |queries| {
        Ok(queries
            .iter()
            .map(|(_, angle)| {
                let at = comfortable_distance(*angle);
                proxemics_data::grid().iter().map(|d| stdx::normal::cdf((at - d) / rise)).collect()
            })
            .collect())
    });
    let mean: Answer<'_> = Box::new(move |queries| {
        Ok(queries
            .iter()
            .map(|(_, angle)| {
                let (folded, _) = skills::proxemics::features::fold(*angle);
                let nearest = proxemics_data::ANGLES
                    .iter()
                    .map(|d| proxemics_data::approach_angle(*d).abs())
                    .min_by(|a, b| (a - folded).abs().total_cmp(&(b - folded).abs()))
                    .unwrap_or(0.0);
                let same: Vec<&Curve> = training.iter().filter(|c| (c.angle.abs() - nearest).abs() < 1e-9).collect();
                let n = same.len().max(1) as f64;
                (0..proxemics_data::grid().len()).map(|i| same.iter().map(|c| c.target[i]).sum::<f64>() / n).collect()
            })
            .collect())
    });
    (formula, mean)
}

fn held_out_table(study: &Study, runs: &[Run], cores: &[Core], seed: u64) -> Result<(), TrainProxemicsError> {
    let held_out = study.curves(&study.held_out);
    let unseen = study.unseen_angle_curves(seed);
    print_str(&format!(
        "held out: participants {:?}, {} curves at 0°, 45°, 90°, {} at 15°, 30°, 60°, 75°\n",
        study.held_out,
        held_out.len(),
        unseen.len()
    ));
    print_str("| model | curve distance | with attributes unknown | middle error | curve distance at unseen angles |\n|---|---:|---:|---:|---:|\n");
    let known = |p: &Profile| *p;
    let unknown = |_: &Profile| Profile::default();
    let (formula, mean) = baselines(study);
    for (name, answer) in [("fixed formula (today)", &formula), ("mean of training participants", &mean)] {
        let (d, m) = figures(answer, &held_out, known)?;
        let (u, _) = figures(answer, &held_out, unknown)?;
        let (a, _) = figures(answer, &unseen, known)?;
        print_str(&format!("| {name} | {d:.3} | {u:.3} | {:.3} m | {a:.3} |\n", m));
    }
    for core in cores {
        let mut rows = Vec::new();
        for run in runs.iter().filter(|r| r.core == *core) {
            let answer: Answer<'_> = Box::new(|q| run.net.curves(q));
            let (d, m) = figures(&answer, &held_out, known)?;
            let (u, _) = figures(&answer, &held_out, unknown)?;
            let (a, _) = figures(&answer, &unseen, known)?;
            rows.push([d, u, m, a]);
        }
        let column = |k: usize| mean_sd(&rows.iter().map(|r| r[k]).collect::<Vec<_>>());
        let ((d, ds), (u, us), (m, ms), (a, as_)) = (column(0), column(1), column(2), column(3));
        print_str(&format!(
            "| {} ({} runs) | {d:.3} ± {ds:.3} | {u:.3} ± {us:.3} | {m:.3} ± {ms:.3} m | {a:.3} ± {as_:.3} |\n",
            core.name(),
            rows.len()
        ));
    }
    Ok(())
}
