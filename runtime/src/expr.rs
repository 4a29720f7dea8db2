//! rhai at run time: one sandboxed engine per tree, every expression compiled once when
//! the tree is compiled, evaluated against the blackboard.
//!
//! The engine is `Engine::new_raw` with only the packages expressions need, and limits on
//! operations, call depth, expression depth and the sizes of strings, arrays and maps: a
//! runaway script stops with a [`EvalError::Limit`], never a hang or a crash.

#![allow(clippy::wildcard_enum_match_arm, reason = "rhai owns EvalAltResult; only the limit errors are told apart")]

use rhai::packages::{BasicArrayPackage, BasicMapPackage, BasicMathPackage, CorePackage, MoreStringPackage, Package};
use rhai::{Dynamic, Engine, EvalAltResult, Identifier, Scope, AST};

use crate::blackboard::{Blackboard, SlotRef};
use crate::clock::Time;
use crate::native::{self, Native};

/// The sandbox's limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// rhai operations per evaluation; about 10–50 ms of work at 1,000,000.
    pub max_operations: u64,
    pub max_call_levels: usize,
    pub max_expr_depth: usize,
    pub max_function_expr_depth: usize,
    /// Bytes.
    pub max_string_size: usize,
    pub max_array_size: usize,
    pub max_map_size: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_operations: 1_000_000,
            max_call_levels: 32,
            max_expr_depth: 64,
            max_function_expr_depth: 32,
            max_string_size: 1 << 20,
            // rhai checks sizes on every change, so a script growing an array one element
            // at a time costs the square of its length: 10,000 keeps a runaway under 0.1 s
            max_array_size: 10_000,
            max_map_size: 10_000,
        }
    }
}

/// The engine every expression of a tree runs in.
pub fn sandboxed_engine(limits: &Limits) -> Engine {
    let mut engine = Engine::new_raw();
    // CorePackage: arithmetic, logic, strings, ranges and iterators; then arrays, maps,
    // string methods and maths. No I/O: there is none to have.
    engine.register_global_module(CorePackage::new().as_shared_module());
    engine.register_global_module(BasicArrayPackage::new().as_shared_module());
    engine.register_global_module(BasicMapPackage::new().as_shared_module());
    engine.register_global_module(MoreStringPackage::new().as_shared_module());
    engine.register_global_module(BasicMathPackage::new().as_shared_module());
    engine.set_max_operations(limits.max_operations);
    engine.set_max_call_levels(limits.max_call_levels);
    engine.set_max_expr_depths(limits.max_expr_depth, limits.max_function_expr_depth);
    engine.set_max_string_size(limits.max_string_size);
    engine.set_max_array_size(limits.max_array_size);
    engine.set_max_map_size(limits.max_map_size);
    engine.set_strict_variables(true);
    engine.on_print(|_| {});
    engine.on_debug(|_, _, _| {});
    engine
}

/// Why an evaluation gave no value.
#[derive(Debug, Clone, PartialEq)]
pub enum EvalError {
    /// A name the expression reads holds nothing: the skill that binds it failed or has not
    /// run.
    Unset(String),
    /// rhai stopped with an error: a type mismatch, a missing property, a division by zero.
    Runtime(String),
    /// A sandbox limit was hit: a fault.
    Limit(String),
    /// A computed argument is outside its port's range (`retry(global.n)` with n = 0): a
    /// fault, never clamped.
    OutOfRange(String),
}

/// Whether the text is an expression, a condition or statements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    Expression,
    /// A `check`: statements whose last value is the result, so that a rhai block
    /// (`check { let n = 2; n > 1 }`) is a condition too.
    Condition,
    Statements,
}

/// One expression or script of the tree, compiled.
pub struct Script {
    ast: AST,
    /// The names it reads (and, for statements, may assign), with their slots.
    names: Vec<(Identifier, SlotRef)>,
    native: Option<Native>,
}

impl Script {
    /// Compiles `text`; `names` are the bound names it mentions, resolved.
    pub(crate) fn compile(
        engine: &Engine,
        text: &str,
        form: Form,
        names: Vec<(String, SlotRef)>,
        allow_native: bool,
    ) -> Result<Script, String> {
        let mut scope = Scope::new();
        for (name, _) in &names {
            scope.push_dynamic(name.as_str(), Dynamic::UNIT);
        }
        let ast = match form {
            Form::Expression => engine.compile_expression_with_scope(&scope, text),
            Form::Condition | Form::Statements => engine.compile_with_scope(&scope, text),
        }
        .map_err(|err| err.to_string())?;
        let resolve = |name: &str| {
            names.iter().find_map(|(n, slot)| match slot {
                SlotRef::Local(i) if n == name => Some(*i),
                SlotRef::Local(_) | SlotRef::Global | SlotRef::Clock => None,
            })
        };
        let native = if !allow_native {
            None
        } else {
            match form {
                Form::Expression | Form::Condition => Native::expression(text, &resolve),
                Form::Statements => Native::script(text, &resolve),
            }
        };
        let names = names.into_iter().map(|(n, s)| (Identifier::from(n.as_str()), s)).collect();
        Ok(Script { ast, names, native })
    }

    pub fn is_native(&self) -> bool {
        self.native.is_some()
    }

    /// Evaluates an expression.
    pub(crate) fn eval(
        &self,
        engine: &Engine,
        scope: &mut Scope<'static>,
        bb: &mut Blackboard,
        now: Time,
    ) -> Result<Dynamic, EvalError> {
        if let Some(native) = &self.native {
            if let Some(value) = native.eval(&BlackboardSlots(bb)) {
                return Ok(to_dynamic(value));
            }
        }
        self.eval_rhai(engine, scope, bb, now)
    }

    /// The rhai path, out of line: its large stack frame would otherwise be set up on
    /// every native evaluation too.
    #[inline(never)]
    fn eval_rhai(
        &self,
        engine: &Engine,
        scope: &mut Scope<'static>,
        bb: &mut Blackboard,
        now: Time,
    ) -> Result<Dynamic, EvalError> {
        self.fill(scope, bb, now, false)?;
        engine.eval_ast_with_scope::<Dynamic>(scope, &self.ast).map_err(classify)
    }

    /// Evaluates a condition: `Ok(Err(value))` when it gave something other than a bool.
    /// The native path answers without building a `Dynamic`.
    pub(crate) fn eval_bool(
        &self,
        engine: &Engine,
        scope: &mut Scope<'static>,
        bb: &mut Blackboard,
        now: Time,
    ) -> Result<Result<bool, Dynamic>, EvalError> {
        if let Some(native) = &self.native {
            match native.eval(&BlackboardSlots(bb)) {
                Some(native::Value::Bool(b)) => return Ok(Ok(b)),
                Some(other) => return Ok(Err(to_dynamic(other))),
                None => {}
            }
        }
        let value = self.eval_rhai(engine, scope, bb, now)?;
        Ok(value.as_bool().map_err(|_| value))
    }

    /// Runs statements, then writes back the names they may have assigned. With `tracing`,
    /// calls `written` with each name whose value changed (and each `global.*` entry).
    #[allow(clippy::too_many_arguments, reason = "the tree's parts it needs, borrowed one by one")]
    pub(crate) fn run(
        &self,
        engine: &Engine,
        scope: &mut Scope<'static>,
        bb: &mut Blackboard,
        now: Time,
        writes: &mut Vec<native::Write>,
        tracing: bool,
        mut written: impl FnMut(&str, &Dynamic),
    ) -> Result<(), EvalError> {
        if let Some(native) = &self.native {
            if native.run(&BlackboardSlots(bb), writes).is_some() {
                for (i, write) in writes.iter().enumerate() {
                    let (slot, value) = (write.slot, write.value());
                    // traced as rhai's path traces: each name's final value, when it changed
                    let last = !writes[i + 1..].iter().any(|w| w.slot == slot);
                    if tracing && last && bb.local(slot).is_none_or(|old| !same(old, &to_dynamic(value))) {
                        if let Some((name, _)) = self.names.iter().find(|(_, s)| *s == SlotRef::Local(slot)) {
                            written(name, &to_dynamic(value));
                        }
                    }
                    bb.set_native(slot, value);
                }
                return Ok(());
            }
        }
        self.run_rhai(engine, scope, bb, now, tracing, written)
    }

    /// The rhai path of [`Script::run`], out of line like [`Script::eval_rhai`].
    #[inline(never)]
    #[allow(clippy::too_many_arguments, reason = "the tree's parts it needs, borrowed one by one")]
    fn run_rhai(
        &self,
        engine: &Engine,
        scope: &mut Scope<'static>,
        bb: &mut Blackboard,
        now: Time,
        tracing: bool,
        mut written: impl FnMut(&str, &Dynamic),
    ) -> Result<(), EvalError> {
        // with tracing on, what `global` held before, to report what the script changed
        let global_before = (tracing && self.names.iter().any(|(_, s)| *s == SlotRef::Global)).then(|| bb.global());
        self.fill(scope, bb, now, true)?;
        engine.run_ast_with_scope(scope, &self.ast).map_err(classify)?;
        if let Some(before) = global_before {
            for (key, value) in bb.global() {
                if before.get(&key).is_none_or(|old| !same(old, &value)) {
                    written(&format!("global.{key}"), &value);
                }
            }
        }
        for (index, (name, slot)) in self.names.iter().enumerate() {
            let SlotRef::Local(slot) = *slot else { continue };
            // `iter_raw` walks the scope from its end, where a script's own `let`s are
            let Some(from_end) = scope.len().checked_sub(index + 1) else { continue };
            let Some((_, _, value)) = scope.iter_raw().nth(from_end) else { continue };
            // a name the script left unset stays unset
            let changed = match bb.local(slot) {
                None => !value.is_unit(),
                Some(old) => !same(old, value),
            };
            if changed {
                if tracing {
                    written(name, value);
                }
                bb.set_local(slot, value.clone());
            }
        }
        Ok(())
    }

    /// Puts the names into rhai's scope. An expression may not read a name that is not
    /// set; a script may assign one, so for it such a name starts as `()` (and reading it
    /// is rhai's run-time error), as on the native path.
    fn fill(&self, scope: &mut Scope<'static>, bb: &mut Blackboard, now: Time, script: bool) -> Result<(), EvalError> {
        scope.clear();
        for (name, slot) in &self.names {
            let value = match bb.get(*slot, now) {
                Some(value) => value,
                None if script => Dynamic::UNIT,
                None => return Err(EvalError::Unset(name.to_string())),
            };
            scope.push_dynamic(name.clone(), value);
        }
        Ok(())
    }
}

/// Equal values for the purpose of "did this script change it": same type and same text.
fn same(a: &Dynamic, b: &Dynamic) -> bool {
    if let (Ok(x), Ok(y)) = (a.as_int(), b.as_int()) {
        return x == y;
    }
    if let (Ok(x), Ok(y)) = (a.as_float(), b.as_float()) {
        return x.to_bits() == y.to_bits();
    }
    if let (Ok(x), Ok(y)) = (a.as_bool(), b.as_bool()) {
        return x == y;
    }
    a.type_name() == b.type_name() && format!("{a:?}") == format!("{b:?}")
}

struct BlackboardSlots<'a>(&'a Blackboard);

impl native::Slots for BlackboardSlots<'_> {
    #[inline]
    fn read(&self, slot: u32) -> Option<native::Value> {
        let value = self.0.local(slot)?;
        if let Ok(i) = value.as_int() {
            Some(native::Value::Int(i))
        } else if let Ok(b) = value.as_bool() {
            Some(native::Value::Bool(b))
        } else {
            value.as_float().ok().map(native::Value::Float)
        }
    }
}

fn to_dynamic(value: native::Value) -> Dynamic {
    match value {
        native::Value::Int(i) => Dynamic::from_int(i),
        native::Value::Float(f) => Dynamic::from_float(f),
        native::Value::Bool(b) => Dynamic::from_bool(b),
    }
}

/// Sorts rhai's errors into limits (faults) and ordinary run-time errors.
fn classify(err: Box<EvalAltResult>) -> EvalError {
    let message = strip_position(&err.to_string());
    match *err {
        EvalAltResult::ErrorTooManyOperations(_) => {
            EvalError::Limit("the script ran too long (more operations than the sandbox allows)".to_owned())
        }
        EvalAltResult::ErrorStackOverflow(_) => {
            EvalError::Limit("the script called functions too deeply (stack limit)".to_owned())
        }
        EvalAltResult::ErrorDataTooLarge(what, _) => {
            EvalError::Limit(format!("the script built a value too large: {}", what.to_lowercase()))
        }
        EvalAltResult::ErrorTooManyModules(_) | EvalAltResult::ErrorTooManyVariables(_) => EvalError::Limit(message),
        _ => EvalError::Runtime(message),
    }
}

/// rhai's messages end in "(line 1, position 6)"; the trace gives the node's place instead.
fn strip_position(message: &str) -> String {
    let trimmed = match message.rfind(" (line ") {
        Some(at) if message.ends_with(')') => &message[..at],
        Some(_) | None => message,
    };
    let mut out = trimmed.to_owned();
    if let Some(first) = out.get(..1) {
        let lower = first.to_lowercase();
        out.replace_range(..1, &lower);
    }
    out
}
