//! Criterion version of `arbor bench`: one tick of each workload W1–W5 (and W5 through
//! rhai), tracing off. `cargo bench -p arbor-runtime --bench workloads`.

use criterion::{criterion_group, criterion_main, Criterion};

use arbor_runtime::run::FixedClock;
use arbor_runtime::{compile_source, workloads, CompileOptions, Registry, Time, Tree};

fn build(source: &str, options: &CompileOptions) -> Tree {
    match compile_source("bench.tree", source, &Registry::new(), options) {
        Ok(tree) => tree,
        Err(diags) => panic!("{diags:#?}"),
    }
}

fn ticks(c: &mut Criterion) {
    let clock = FixedClock(Time::ZERO);
    let mut group = c.benchmark_group("tick");
    let rhai_only = CompileOptions { native_fast_path: false, ..CompileOptions::default() };
    let mut cases: Vec<(String, workloads::Workload, CompileOptions)> =
        workloads::all().into_iter().map(|w| (w.name.to_owned(), w, CompileOptions::default())).collect();
    cases.push(("W5-script-rhai".to_owned(), workloads::script(), rhai_only));
    for (name, workload, options) in cases {
        let mut tree = build(&workload.source, &options);
        assert_eq!(tree.tick(&clock), workload.expect, "{name}");
        group.bench_function(&name, |b| b.iter(|| std::hint::black_box(tree.tick(&clock))));
    }
    group.finish();
}

criterion_group!(benches, ticks);
criterion_main!(benches);
