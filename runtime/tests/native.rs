//! The native fast path gives exactly what rhai gives, whenever it gives anything.

use arbor_runtime::expr::{sandboxed_engine, Limits};
use arbor_runtime::native::{Native, Slots, Value};
use arbor_runtime::{workloads, CompileOptions, Registry};
use proptest::prelude::*;
use rhai::{Dynamic, Scope};

mod support;

struct Fixed([Value; 3]);

impl Slots for Fixed {
    fn read(&self, slot: u32) -> Option<Value> {
        self.0.get(slot as usize).copied()
    }
}

const NAMES: [&str; 3] = ["x", "y", "b"];

fn resolve(name: &str) -> Option<u32> {
    NAMES.iter().position(|n| *n == name).map(|i| i as u32)
}

/// Random expressions over `x` (int), `y` (float), `b` (bool) and literals.
fn expr() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        Just("x".to_owned()),
        Just("y".to_owned()),
        Just("b".to_owned()),
        (-20_i64..20).prop_map(|i| i.to_string()),
        (0_u32..400).prop_map(|f| format!("{}.{}", f / 10, f % 10)),
        Just("true".to_owned()),
        Just("false".to_owned()),
        Just("9223372036854775807".to_owned()),
    ];
    leaf.prop_recursive(4, 24, 2, |inner| {
        let ops = prop_oneof![
            Just("+"),
            Just("-"),
            Just("*"),
            Just("/"),
            Just("%"),
            Just("=="),
            Just("!="),
            Just("<"),
            Just("<="),
            Just(">"),
            Just(">="),
            Just("&&"),
            Just("||")
        ];
        prop_oneof![
            (inner.clone(), ops, inner.clone()).prop_map(|(a, op, b)| format!("{a} {op} {b}")),
            inner.clone().prop_map(|a| format!("({a})")),
            inner.clone().prop_map(|a| format!("!{a}")),
            inner.prop_map(|a| format!("-{a}")),
        ]
    })
}

fn rhai_value(value: &Dynamic) -> Option<Value> {
    if let Ok(i) = value.as_int() {
        Some(Value::Int(i))
    } else if let Ok(f) = value.as_float() {
        Some(Value::Float(f))
    } else {
        value.as_bool().ok().map(Value::Bool)
    }
}

fn same(a: Value, b: Value) -> bool {
    match (a, b) {
        (Value::Float(x), Value::Float(y)) => x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
        _ => a == b,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn native_agrees_with_rhai(text in expr(), x in -5_i64..30, y in -3.0_f64..12.0, b: bool) {
        let engine = sandboxed_engine(&Limits::default());
        let mut scope = Scope::new();
        scope.push("x", x);
        scope.push("y", y);
        scope.push("b", b);
        let by_rhai = engine.compile_expression_with_scope(&scope, &text)
            .ok()
            .and_then(|ast| engine.eval_ast_with_scope::<Dynamic>(&mut scope, &ast).ok());
        if let Some(native) = Native::expression(&text, &resolve) {
            if let Some(value) = native.eval(&Fixed([Value::Int(x), Value::Float(y), Value::Bool(b)])) {
                let by_rhai = by_rhai.as_ref().and_then(rhai_value);
                prop_assert!(by_rhai.is_some_and(|r| same(r, value)), "{text}: native {value:?}, rhai {by_rhai:?}");
            }
        }
    }
}

#[test]
fn the_conditions_of_the_workloads_are_native() {
    let registry = Registry::new();
    let blackboard = support::build(&workloads::blackboard().source, &registry, &CompileOptions::default());
    assert_eq!(blackboard.native_expressions(), (100, 100));
    let script = support::build(&workloads::script().source, &registry, &CompileOptions::default());
    assert_eq!(script.native_expressions(), (1000, 1000));
    let off = CompileOptions { native_fast_path: false, ..CompileOptions::default() };
    let through_rhai = support::build(&workloads::script().source, &registry, &off);
    assert_eq!(through_rhai.native_expressions(), (0, 1000));
}

#[test]
fn what_the_fast_path_leaves_to_rhai() {
    for text in ["global.x > 1", "x.len() > 0", "x > 1 < 2", "\"a\" == x", "x ?? 1", "1_000 > x", "x ** 2"] {
        assert_eq!(Native::expression(text, &resolve), None, "{text}");
    }
    assert!(Native::expression("x > 3 && y < 10.5 || !b", &resolve).is_some());
    assert!(Native::script("if x >= 0 { x = x + 1; }", &resolve).is_some());
    assert!(Native::script("let z = 1;", &resolve).is_none());
}
