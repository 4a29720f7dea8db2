//! Parse, and parse + check, of generated programs: 1 MB (about 32,000 nodes) and
//! 40,000 nodes (about 1.3 MB). The target is 1 MB ≈ 40,000 nodes parsed and checked in
//! under 100 ms. Run with `cargo bench -p arbor-lang --features testgen --bench parse_check`;
//! the figures are in `docs/PERFORMANCE.md`.

use std::hint::black_box;

use arbor_lang as lang;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use lang::testgen::{count_nodes, large_program, program_with_nodes};
use lang::{CheckOptions, FileId};

const SEED: u64 = 42;

fn bench(c: &mut Criterion) {
    let inputs = [("1MB", large_program(1 << 20, SEED)), ("40k_nodes", program_with_nodes(40_000, SEED))];
    for (name, text) in &inputs {
        let (file, parsed) = lang::parse(FileId(0), text);
        let (_, checked) = lang::check_source("bench.tree", text, lang::catalog::fixture(), &CheckOptions::default());
        println!(
            "{name}: {} bytes, {} lines, {} trees, {} nodes; {} parse and {} check diagnostics",
            text.len(),
            text.lines().count(),
            file.trees.len(),
            count_nodes(&file),
            parsed.len(),
            checked.len()
        );
    }

    let mut group = c.benchmark_group("parse");
    group.sample_size(20);
    for (name, text) in &inputs {
        group.throughput(Throughput::Bytes(text.len() as u64));
        group.bench_with_input(BenchmarkId::from_parameter(name), text, |b, text| {
            b.iter(|| lang::parse(FileId(0), black_box(text)))
        });
    }
    group.finish();

    let mut group = c.benchmark_group("parse_check");
    group.sample_size(20);
    for (name, text) in &inputs {
        group.throughput(Throughput::Bytes(text.len() as u64));
        group.bench_with_input(BenchmarkId::from_parameter(name), text, |b, text| {
            b.iter(|| {
                lang::check_source("bench.tree", black_box(text), lang::catalog::fixture(), &CheckOptions::default())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
