//! The benchmark workloads W1–W5 of `shared/bench/WORKLOADS.md`, as `.tree` sources, so
//! Arbor runs the same trees as the engines it is compared with.

use std::fmt::Write as _;

use crate::status::Status;

/// One workload: its name in `RESULT` lines, the program, node visits per tick, and the
/// root's status on every tick.
pub struct Workload {
    pub name: &'static str,
    pub source: String,
    pub visits: u64,
    pub expect: Status,
}

/// W1–W5, in order; `W5-script-rhai` is W5 with the native fast path off.
pub fn all() -> Vec<Workload> {
    vec![flat(), deep(), running(), blackboard(), script()]
}

/// W1: a `sequence` of 1,000 leaves that succeed.
pub fn flat() -> Workload {
    let mut source = String::from("tree main {\n  sequence {\n");
    for _ in 0..1000 {
        source.push_str("    succeed\n");
    }
    source.push_str("  }\n}\n");
    Workload { name: "W1-flat", source, visits: 1001, expect: Status::Success }
}

/// W2: a full binary tree of 10 levels, sequences on even levels and fallbacks on odd
/// ones, built so that every node is visited on every tick.
pub fn deep() -> Workload {
    fn build(level: u32, required: Status, out: &mut String) {
        let indent = "  ".repeat(level as usize + 1);
        if level == 9 {
            let leaf = if required == Status::Success { "succeed" } else { "fail" };
            let _ = writeln!(out, "{indent}{leaf}");
            return;
        }
        let is_sequence = level.is_multiple_of(2);
        let _ = writeln!(out, "{indent}{} {{", if is_sequence { "sequence" } else { "fallback" });
        build(level + 1, if is_sequence { Status::Success } else { Status::Failure }, out);
        build(level + 1, required, out);
        let _ = writeln!(out, "{indent}}}");
    }
    let mut source = String::from("tree main {\n");
    build(0, Status::Success, &mut source);
    source.push_str("}\n");
    Workload { name: "W2-deep", source, visits: 1023, expect: Status::Success }
}

/// W3: a `reactive_sequence` of 100 guards that succeed and one action that runs forever.
pub fn running() -> Workload {
    let mut source = String::from("tree main {\n  reactive_sequence {\n");
    for _ in 0..100 {
        source.push_str("    succeed\n");
    }
    source.push_str("    running\n  }\n}\n");
    Workload { name: "W3-running", source, visits: 102, expect: Status::Running }
}

/// W4: a sequence of 100 leaves; leaf `i` reads `v<i>`, checks it is not negative and
/// writes `v<i> + 1` back.
pub fn blackboard() -> Workload {
    let params: Vec<String> = (0..100).map(|i| format!("v{i}: int = 0")).collect();
    let mut source = format!("tree main({}) {{\n  sequence {{\n", params.join(", "));
    for i in 0..100 {
        let _ = writeln!(source, "    do {{ if v{i} >= 0 {{ v{i} = v{i} + 1; }} }}");
    }
    source.push_str("  }\n}\n");
    Workload { name: "W4-blackboard", source, visits: 101, expect: Status::Success }
}

/// W5: the condition `x > 3 && y < 10` (x = 5, y = 7) in 1,000 `check` leaves of a
/// sequence.
pub fn script() -> Workload {
    let mut source = String::from("tree main(x: int = 5, y: int = 7) {\n  sequence {\n");
    for _ in 0..1000 {
        source.push_str("    check x > 3 && y < 10\n");
    }
    source.push_str("  }\n}\n");
    Workload { name: "W5-script", source, visits: 1001, expect: Status::Success }
}
