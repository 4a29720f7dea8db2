//! rhai expressions and scripts at check time: compile them once to find syntax
//! errors at their exact place, names read that nothing binds, and the names they
//! read (which the runtime resolves to blackboard slots).

#![allow(clippy::wildcard_enum_match_arm, reason = "rhai owns these enums; only a few variants matter here")]

use std::cell::RefCell;
use std::collections::HashMap;

use rhai::{ASTNode, Engine, Expr as RhaiExpr, ParseErrorType, Position, Scope};

/// Names every expression may read without binding them.
pub const AMBIENT: [&str; 2] = ["global", "clock"];

/// Whether the text is one expression (`check`, conditions, interpolations) or
/// statements (`do { … }`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ExprKind {
    Expression,
    /// A `check`: an expression, or else rhai statements whose last value is the result
    /// (`check { let n = 2; n > 1 }`). Errors are reported as for an expression.
    Condition,
    Statements,
}

/// A problem in an expression, at a byte offset in its text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ExprProblem {
    /// `name` is read (or assigned) but not bound.
    Unbound { name: String, offset: usize },
    /// rhai could not parse the text.
    Syntax { message: String, offset: usize },
}

/// What compiling one expression found.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ExprReport {
    /// Bound names the expression reads, each once, in order of first use.
    pub reads: Vec<String>,
    /// `face.name`: a field read directly from a bound name, with the field's offset.
    pub fields: Vec<FieldRead>,
    /// Operators whose operands may have types the checker knows: `face.known == 3`.
    pub operations: Vec<Operation>,
    pub problems: Vec<ExprProblem>,
}

/// What an operator does with its operands, for type checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpClass {
    /// `== != < <= > >=`: both sides must be of one kind
    Compare,
    /// `+ - * / % **`: numbers (`+` also joins text to anything)
    Arithmetic,
    /// `&& || !`: every operand a bool
    Logic,
}

/// An operator in an expression and its operands: `visitor.distance > "far"`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Operation {
    /// as written: `">"`, `"&&"`, `"!"`
    pub symbol: String,
    pub class: OpClass,
    /// Byte offset of the operator in the expression's text.
    pub offset: usize,
    pub operands: Vec<OperandAt>,
}

/// One operand of an [`Operation`], with where it starts and how it reads.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OperandAt {
    pub operand: Operand,
    pub offset: usize,
    /// the operand as users read it: `visitor.distance`, `"far"`, `3`
    pub text: String,
}

/// What an operand is, as far as compiling tells; only the checker knows the types of names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Operand {
    Int,
    Float,
    Bool,
    /// a string literal, plain or interpolated
    Text,
    /// a name bound outside the expression: `n`
    Name(String),
    /// a field read from such a name: `face.known`
    Field(String, String),
    /// anything else, whose type is known only when it runs
    Unknown,
}

/// A field read from a bound name: `face.name`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldRead {
    pub name: String,
    pub field: String,
    /// Byte offset of the field in the expression's text.
    pub offset: usize,
}

/// Compiles expressions with a rhai engine that has no packages and strict
/// variables, so that reading an unbound name is a compile-time error.
pub struct ExprChecker {
    engine: Engine,
    /// Reports by kind, text and the bound names the text mentions: programs repeat
    /// their conditions (`face.known`, `retries < 3`) and each is compiled once.
    cache: RefCell<HashMap<(ExprKind, String, String), ExprReport>>,
}

impl Default for ExprChecker {
    fn default() -> Self {
        ExprChecker::new()
    }
}

impl ExprChecker {
    pub fn new() -> ExprChecker {
        let mut engine = Engine::new_raw();
        engine.set_strict_variables(true);
        // Deep expressions are refused by rhai itself instead of overflowing the stack.
        engine.set_max_expr_depths(64, 32);
        // Only errors and names are wanted here: optimising the AST is wasted work.
        engine.set_optimization_level(rhai::OptimizationLevel::None);
        ExprChecker { engine, cache: RefCell::default() }
    }

    /// Compiles `text` where `bound` names are in scope.
    pub fn check(&self, text: &str, kind: ExprKind, bound: &[&str]) -> ExprReport {
        // A name the text never mentions cannot change what compiling it finds.
        let words: Vec<&str> = text.split(|c: char| !is_word_char(c)).filter(|w| !w.is_empty()).collect();
        let mut mentioned: Vec<&str> = Vec::new();
        for &name in bound {
            if !mentioned.contains(&name) && words.contains(&name) {
                mentioned.push(name);
            }
        }
        let key = (kind, text.to_owned(), mentioned.join(" "));
        if let Some(report) = self.cache.borrow().get(&key) {
            return report.clone();
        }
        let report = match kind {
            ExprKind::Expression | ExprKind::Statements => self.compile(text, kind, &mentioned),
            ExprKind::Condition => {
                let as_expression = self.compile(text, ExprKind::Expression, &mentioned);
                let syntax = |r: &ExprReport| r.problems.iter().any(|p| matches!(p, ExprProblem::Syntax { .. }));
                if syntax(&as_expression) {
                    let as_statements = self.compile(text, ExprKind::Statements, &mentioned);
                    if syntax(&as_statements) {
                        as_expression
                    } else {
                        as_statements
                    }
                } else {
                    as_expression
                }
            }
        };
        self.cache.borrow_mut().insert(key, report.clone());
        report
    }

    fn compile(&self, text: &str, kind: ExprKind, bound: &[&str]) -> ExprReport {
        let mut scope = Scope::new();
        for name in AMBIENT.iter().chain(bound) {
            scope.push_dynamic(*name, rhai::Dynamic::UNIT);
        }
        let mut report = ExprReport::default();
        let mut unbound: Vec<String> = Vec::new();
        // Each compile stops at its first error: bind what was unbound and compile
        // again, so that every unbound name and a later syntax error are all found.
        loop {
            let result = match kind {
                ExprKind::Expression => self.engine.compile_expression_with_scope(&scope, text),
                ExprKind::Condition | ExprKind::Statements => self.engine.compile_with_scope(&scope, text),
            };
            match result {
                Ok(ast) => {
                    collect_reads(&ast, text, bound, &mut report);
                    break;
                }
                Err(err) => {
                    let offset = offset_of(text, err.position());
                    match err.err_type() {
                        ParseErrorType::VariableUndefined(name) if !unbound.contains(name) => {
                            unbound.push(name.clone());
                            report.problems.push(ExprProblem::Unbound { name: name.clone(), offset });
                            scope.push_dynamic(name.clone(), rhai::Dynamic::UNIT);
                        }
                        other => {
                            report.problems.push(ExprProblem::Syntax { message: describe(other), offset });
                            // No AST to walk: count the bound names the text mentions as read,
                            // so a typo does not also make a binding look unused.
                            for name in bound.iter().chain(&AMBIENT) {
                                if mentions(text, name) && !report.reads.iter().any(|r| r == name) {
                                    report.reads.push((*name).to_owned());
                                }
                            }
                            break;
                        }
                    }
                }
            }
        }
        report
    }
}

/// The bound names an AST reads, and the fields it reads from them.
fn collect_reads(ast: &rhai::AST, text: &str, bound: &[&str], report: &mut ExprReport) {
    let is_bound = |name: &str| bound.contains(&name) || AMBIENT.contains(&name);
    ast.walk(&mut |path: &[ASTNode]| {
        match path.last() {
            Some(ASTNode::Expr(RhaiExpr::Variable(var, ..))) => {
                let name = var.1.as_str();
                if var.2.is_empty() && is_bound(name) && !report.reads.iter().any(|r| r == name) {
                    report.reads.push(name.to_owned());
                }
            }
            Some(ASTNode::Expr(RhaiExpr::FnCall(call, pos))) => {
                let class = match (call.name.as_str(), call.args.len()) {
                    ("==" | "!=" | "<" | "<=" | ">" | ">=", 2) => OpClass::Compare,
                    ("+" | "-" | "*" | "/" | "%" | "**", 2) => OpClass::Arithmetic,
                    ("!", 1) => OpClass::Logic,
                    _ => return true,
                };
                // an operator, not a function of the same name: `"+"` is not callable by name
                if call.op_token.is_some() {
                    let operands = call.args.iter().map(|arg| operand(arg, text, &is_bound)).collect();
                    report.operations.push(Operation {
                        symbol: call.name.to_string(),
                        class,
                        offset: offset_of(text, *pos),
                        operands,
                    });
                }
            }
            Some(ASTNode::Expr(expr @ (RhaiExpr::And(list, pos) | RhaiExpr::Or(list, pos)))) => {
                let symbol = if matches!(expr, RhaiExpr::And(..)) { "&&" } else { "||" };
                report.operations.push(Operation {
                    symbol: symbol.to_owned(),
                    class: OpClass::Logic,
                    offset: offset_of(text, *pos),
                    operands: list.iter().map(|arg| operand(arg, text, &is_bound)).collect(),
                });
            }
            Some(ASTNode::Expr(RhaiExpr::Dot(dot, ..))) => {
                let RhaiExpr::Variable(var, ..) = &dot.lhs else { return true };
                // a `let` of the script itself shadows the bound name: not a record of ours
                if var.0.is_some() {
                    return true;
                }
                let property = match &dot.rhs {
                    RhaiExpr::Dot(inner, ..) | RhaiExpr::Index(inner, ..) => &inner.lhs,
                    other => other,
                };
                if let RhaiExpr::Property(prop, pos) = property {
                    let name = var.1.as_str();
                    if var.2.is_empty() && is_bound(name) {
                        report.fields.push(FieldRead {
                            name: name.to_owned(),
                            field: prop.2.to_string(),
                            offset: offset_of(text, *pos),
                        });
                    }
                }
            }
            Some(_) | None => {}
        }
        true
    });
}

/// What an operand is: a literal, a bound name, a field of one, or something else.
fn operand(expr: &RhaiExpr, text: &str, is_bound: &dyn Fn(&str) -> bool) -> OperandAt {
    let offset = offset_of(text, expr.start_position());
    let at = |operand: Operand, shown: String| OperandAt { operand, offset, text: shown };
    // a name of ours: read from outside the expression, not a `let` of the script
    let outer = |var: &(Option<std::num::NonZeroUsize>, rhai::ImmutableString, rhai::Namespace, u64)| {
        (var.0.is_none() && var.2.is_empty() && is_bound(var.1.as_str())).then(|| var.1.to_string())
    };
    match expr {
        RhaiExpr::IntegerConstant(n, _) => at(Operand::Int, n.to_string()),
        RhaiExpr::FloatConstant(x, _) => at(Operand::Float, x.to_string()),
        RhaiExpr::BoolConstant(b, _) => at(Operand::Bool, b.to_string()),
        RhaiExpr::StringConstant(s, _) => at(Operand::Text, format!("{:?}", s.as_str())),
        RhaiExpr::InterpolatedString(..) => at(Operand::Text, "the interpolated string".to_owned()),
        RhaiExpr::Variable(var, ..) => match outer(var.as_ref()) {
            Some(name) => at(Operand::Name(name.clone()), name),
            None => at(Operand::Unknown, String::new()),
        },
        RhaiExpr::Dot(dot, ..) => match (&dot.lhs, &dot.rhs) {
            (RhaiExpr::Variable(var, ..), RhaiExpr::Property(prop, _)) => match outer(var.as_ref()) {
                Some(name) => {
                    let field = prop.2.to_string();
                    let shown = format!("{name}.{field}");
                    at(Operand::Field(name, field), shown)
                }
                None => at(Operand::Unknown, String::new()),
            },
            _ => at(Operand::Unknown, String::new()),
        },
        _ => at(Operand::Unknown, String::new()),
    }
}

/// Whether `name` occurs in `text` as a whole word.
fn mentions(text: &str, name: &str) -> bool {
    text.match_indices(name).any(|(at, _)| {
        let before = text[..at].chars().next_back();
        let after = text[at + name.len()..].chars().next();
        !before.is_some_and(is_word_char) && !after.is_some_and(is_word_char)
    })
}

/// A character of a name: what rhai identifiers are made of.
fn is_word_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// A rhai parse error in our words: lower-case, no full stop.
fn describe(err: &ParseErrorType) -> String {
    if matches!(err, ParseErrorType::UnexpectedEOF) {
        return "incomplete expression".to_owned();
    }
    let text = err.to_string();
    let text = text.trim_end_matches('.');
    let mut chars = text.chars();
    match chars.next() {
        Some(first) => first.to_lowercase().chain(chars).collect(),
        None => "invalid expression".to_owned(),
    }
}

/// The byte offset in `text` of a rhai position (1-based line and character column).
fn offset_of(text: &str, pos: Position) -> usize {
    let (Some(line), Some(col)) = (pos.line(), pos.position()) else {
        return text.len();
    };
    let mut offset = 0;
    for (i, line_text) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            let within: usize = line_text.chars().take(col.saturating_sub(1)).map(char::len_utf8).sum();
            return (offset + within).min(text.len());
        }
        offset += line_text.len();
    }
    text.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_unbound_names_and_reads() {
        let checker = ExprChecker::new();
        let report = checker.check("face.name == \"x\" && y > global.limit", ExprKind::Expression, &["face"]);
        assert_eq!(report.reads, ["face", "global"]);
        let fields: Vec<_> = report.fields.iter().map(|f| (f.name.as_str(), f.field.as_str(), f.offset)).collect();
        assert_eq!(fields, [("face", "name", 5), ("global", "limit", 31)]);
        assert_eq!(report.problems, [ExprProblem::Unbound { name: "y".to_owned(), offset: 20 }]);
    }

    #[test]
    fn reports_syntax_errors_at_their_place() {
        let checker = ExprChecker::new();
        let report = checker.check("risk.max >\n  * 2", ExprKind::Expression, &["risk"]);
        let [ExprProblem::Syntax { offset, .. }] = report.problems.as_slice() else {
            panic!("expected one syntax error, got {:?}", report.problems);
        };
        assert_eq!(*offset, 13);
    }

    #[test]
    fn scripts_may_declare_locals() {
        let checker = ExprChecker::new();
        let report = checker.check("let a = count + 1; count = a;", ExprKind::Statements, &["count"]);
        assert!(report.problems.is_empty(), "{:?}", report.problems);
        assert_eq!(report.reads, ["count"]);
    }

    #[test]
    fn a_remembered_report_depends_on_the_names_in_scope() {
        let checker = ExprChecker::new();
        let unbound = checker.check("count + 1", ExprKind::Expression, &["face"]);
        assert_eq!(unbound.problems, [ExprProblem::Unbound { name: "count".to_owned(), offset: 0 }]);
        let bound = checker.check("count + 1", ExprKind::Expression, &["face", "count"]);
        assert!(bound.problems.is_empty(), "{:?}", bound.problems);
        assert_eq!(bound.reads, ["count"]);
        // names the text does not mention do not matter
        assert_eq!(checker.check("count + 1", ExprKind::Expression, &["count", "risk"]), bound);
        assert_eq!(checker.check("count + 1", ExprKind::Statements, &[]), unbound);
    }
}
