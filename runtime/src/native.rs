//! The native fast path: expressions and small scripts over names, numbers and booleans,
//! evaluated without entering rhai.
//!
//! Conditions such as `x > 3 && y < 10` are most of what trees evaluate. When the text is
//! only comparisons, arithmetic and boolean operators over local names and number or
//! boolean literals (and, in scripts, assignments and `if`), it is compiled here as well
//! as by rhai. On every evaluation the native form runs first; whenever it meets anything
//! it does not model exactly — a value that is not an int, float or bool, an overflow, a
//! division by zero, a type mismatch — it gives up without side effects and rhai evaluates
//! the text instead, so both paths always give the same result.

/// A value the fast path models. A 64-bit tag keeps the payload aligned, so values move
/// in registers rather than through unaligned stack copies (measured: W4 took 48 ns a
/// visit with the default 8-bit tag).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(u64)]
pub enum Value {
    Int(i64),
    Float(f64),
    Bool(bool),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

#[derive(Debug, Clone, PartialEq)]
enum Expr {
    Const(Value),
    Slot(u32),
    Not(Box<Expr>),
    Neg(Box<Expr>),
    Bin(BinOp, Box<Expr>, Box<Expr>),
    And(Box<Expr>, Box<Expr>),
    Or(Box<Expr>, Box<Expr>),
}

#[derive(Debug, Clone, PartialEq)]
enum Stmt {
    Assign(u32, Expr),
    If(Expr, Vec<Stmt>, Vec<Stmt>),
}

/// A compiled expression or script.
#[derive(Debug, Clone, PartialEq)]
pub struct Native(Form);

#[derive(Debug, Clone, PartialEq)]
enum Form {
    Expr(Expr),
    Script(Vec<Stmt>),
    /// A script that makes at most one write, as the last thing it does on every path
    /// (`if v >= 0 { v = v + 1; }`): it can run against the blackboard directly, because
    /// nothing can fail after its write.
    SingleWrite(Vec<Stmt>),
}

/// At most this many writes per script run; longer scripts go to rhai.
const MAX_WRITES: usize = 8;

/// Reads and writes of local slots during one evaluation.
pub trait Slots {
    fn read(&self, slot: u32) -> Option<Value>;
}

impl Native {
    /// Compiles an expression; `None` when it is outside the fast path. `resolve` gives
    /// the local slot of a name, `None` for anything else (`global`, `clock`, functions).
    pub fn expression(text: &str, resolve: &dyn Fn(&str) -> Option<u32>) -> Option<Native> {
        let mut parser = Parser::new(text, resolve)?;
        let expr = parser.expr(0)?;
        parser.at_end().then_some(Native(Form::Expr(expr)))
    }

    /// Compiles statements; `None` when they are outside the fast path.
    pub fn script(text: &str, resolve: &dyn Fn(&str) -> Option<u32>) -> Option<Native> {
        let mut parser = Parser::new(text, resolve)?;
        let stmts = parser.stmts()?;
        if !parser.at_end() || count_assignments(&stmts) > MAX_WRITES {
            return None;
        }
        Some(Native(if single_write(&stmts) { Form::SingleWrite(stmts) } else { Form::Script(stmts) }))
    }

    /// Evaluates an expression: `None` means "ask rhai".
    #[inline]
    pub fn eval<S: Slots>(&self, slots: &S) -> Option<Value> {
        match &self.0 {
            Form::Expr(expr) => eval(expr, &Pending { slots, writes: &[] }),
            Form::Script(_) | Form::SingleWrite(_) => None,
        }
    }

    /// Runs a script; on success returns the writes to apply, in order. `None` means
    /// "ask rhai", and nothing was written.
    pub fn run<S: Slots>(&self, slots: &S, writes: &mut Vec<(u32, Value)>) -> Option<()> {
        writes.clear();
        let stmts = match &self.0 {
            Form::Script(stmts) => stmts,
            Form::SingleWrite(stmts) => {
                if let Some(write) = single(stmts, slots)? {
                    writes.push(write);
                }
                return Some(());
            }
            Form::Expr(_) => return None,
        };
        for stmt in stmts {
            exec(stmt, slots, writes)?;
        }
        Some(())
    }
}

/// Whether `stmts` write at most once, as their last step on every path.
fn single_write(stmts: &[Stmt]) -> bool {
    let Some((last, before)) = stmts.split_last() else { return true };
    before.iter().all(|s| count_assignments(std::slice::from_ref(s)) == 0)
        && match last {
            Stmt::Assign(..) => true,
            Stmt::If(_, then, otherwise) => single_write(then) && single_write(otherwise),
        }
}

/// Runs a [`single_write`] script: the write it makes, if any.
fn single<S: Slots>(stmts: &[Stmt], slots: &S) -> Option<Option<(u32, Value)>> {
    let pending = Pending { slots, writes: &[] };
    let mut stmts = stmts;
    loop {
        let Some((last, before)) = stmts.split_last() else { return Some(None) };
        // statements before the last hold no writes: only their conditions can fail
        for stmt in before {
            check_only(stmt, &pending)?;
        }
        match last {
            Stmt::Assign(slot, expr) => return Some(Some((*slot, eval(expr, &pending)?))),
            Stmt::If(cond, then, otherwise) => {
                let Value::Bool(holds) = eval(cond, &pending)? else { return None };
                stmts = if holds { then } else { otherwise };
            }
        }
    }
}

/// Evaluates the conditions of a statement without writes.
fn check_only<S: Slots>(stmt: &Stmt, pending: &Pending<S>) -> Option<()> {
    match stmt {
        Stmt::Assign(..) => None,
        Stmt::If(cond, then, otherwise) => {
            let Value::Bool(holds) = eval(cond, pending)? else { return None };
            for stmt in if holds { then } else { otherwise } {
                check_only(stmt, pending)?;
            }
            Some(())
        }
    }
}

fn count_assignments(stmts: &[Stmt]) -> usize {
    stmts
        .iter()
        .map(|s| match s {
            Stmt::Assign(..) => 1,
            Stmt::If(_, a, b) => count_assignments(a) + count_assignments(b),
        })
        .sum()
}

/// Slots as seen during a script: writes made so far shadow the blackboard.
struct Pending<'a, S> {
    slots: &'a S,
    writes: &'a [(u32, Value)],
}

impl<S: Slots> Pending<'_, S> {
    #[inline]
    fn read(&self, slot: u32) -> Option<Value> {
        match self.writes.iter().rev().find(|(s, _)| *s == slot) {
            Some((_, value)) => Some(*value),
            None => self.slots.read(slot),
        }
    }
}

fn exec<S: Slots>(stmt: &Stmt, slots: &S, writes: &mut Vec<(u32, Value)>) -> Option<()> {
    match stmt {
        Stmt::Assign(slot, expr) => {
            let value = eval(expr, &Pending { slots, writes })?;
            if writes.len() >= MAX_WRITES {
                return None;
            }
            writes.push((*slot, value));
        }
        Stmt::If(cond, then, otherwise) => {
            let Value::Bool(holds) = eval(cond, &Pending { slots, writes })? else { return None };
            for stmt in if holds { then } else { otherwise } {
                exec(stmt, slots, writes)?;
            }
        }
    }
    Some(())
}

fn eval<S: Slots>(expr: &Expr, slots: &Pending<S>) -> Option<Value> {
    Some(match expr {
        Expr::Const(value) => *value,
        Expr::Slot(slot) => slots.read(*slot)?,
        Expr::Not(inner) => match eval(inner, slots)? {
            Value::Bool(b) => Value::Bool(!b),
            Value::Int(_) | Value::Float(_) => return None,
        },
        Expr::Neg(inner) => match eval(inner, slots)? {
            Value::Int(i) => Value::Int(i.checked_neg()?),
            Value::Float(f) => Value::Float(-f),
            Value::Bool(_) => return None,
        },
        Expr::And(a, b) => match eval(a, slots)? {
            Value::Bool(false) => Value::Bool(false),
            Value::Bool(true) => match eval(b, slots)? {
                Value::Bool(b) => Value::Bool(b),
                Value::Int(_) | Value::Float(_) => return None,
            },
            Value::Int(_) | Value::Float(_) => return None,
        },
        Expr::Or(a, b) => match eval(a, slots)? {
            Value::Bool(true) => Value::Bool(true),
            Value::Bool(false) => match eval(b, slots)? {
                Value::Bool(b) => Value::Bool(b),
                Value::Int(_) | Value::Float(_) => return None,
            },
            Value::Int(_) | Value::Float(_) => return None,
        },
        Expr::Bin(op, a, b) => binary(*op, eval(a, slots)?, eval(b, slots)?)?,
    })
}

#[inline]
fn binary(op: BinOp, a: Value, b: Value) -> Option<Value> {
    use Value::{Bool, Float, Int};
    Some(match (a, b) {
        (Int(x), Int(y)) => match op {
            BinOp::Add => Int(x.checked_add(y)?),
            BinOp::Sub => Int(x.checked_sub(y)?),
            BinOp::Mul => Int(x.checked_mul(y)?),
            BinOp::Div => Int(x.checked_div(y)?),
            BinOp::Rem => Int(x.checked_rem(y)?),
            BinOp::Eq => Bool(x == y),
            BinOp::Ne => Bool(x != y),
            BinOp::Lt => Bool(x < y),
            BinOp::Le => Bool(x <= y),
            BinOp::Gt => Bool(x > y),
            BinOp::Ge => Bool(x >= y),
        },
        (Bool(x), Bool(y)) => match op {
            BinOp::Eq => Bool(x == y),
            BinOp::Ne => Bool(x != y),
            BinOp::Add
            | BinOp::Sub
            | BinOp::Mul
            | BinOp::Div
            | BinOp::Rem
            | BinOp::Lt
            | BinOp::Le
            | BinOp::Gt
            | BinOp::Ge => return None,
        },
        (Int(_) | Float(_), Int(_) | Float(_)) => {
            let (x, y) = (as_f64(a), as_f64(b));
            match op {
                BinOp::Add => Float(x + y),
                BinOp::Sub => Float(x - y),
                BinOp::Mul => Float(x * y),
                // rhai's own rules for these corners are not worth modelling
                BinOp::Div | BinOp::Rem if y == 0.0 => return None,
                BinOp::Div => Float(x / y),
                BinOp::Rem => Float(x % y),
                BinOp::Eq => Bool(x == y),
                BinOp::Ne => Bool(x != y),
                BinOp::Lt => Bool(x < y),
                BinOp::Le => Bool(x <= y),
                BinOp::Gt => Bool(x > y),
                BinOp::Ge => Bool(x >= y),
            }
        }
        (Bool(_), Int(_) | Float(_)) | (Int(_) | Float(_), Bool(_)) => return None,
    })
}

fn as_f64(value: Value) -> f64 {
    match value {
        Value::Int(i) => i as f64,
        Value::Float(f) => f,
        Value::Bool(_) => f64::NAN,
    }
}

// ---------------------------------------------------------------------------------------
// Parsing the subset
// ---------------------------------------------------------------------------------------

#[derive(Debug, Clone, PartialEq)]
enum Token<'a> {
    Name(&'a str),
    Int(i64),
    Float(f64),
    Op(&'static str),
}

const OPERATORS: [&str; 24] = [
    "&&", "||", "==", "!=", "<=", ">=", "+=", "-=", "*=", "<", ">", "+", "-", "*", "/", "%", "!", "(", ")", "=", "{",
    "}", ";", ",",
];

fn tokenize(text: &str) -> Option<Vec<Token<'_>>> {
    let bytes = text.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            tokens.push(Token::Name(&text[start..i]));
        } else if c.is_ascii_digit() {
            let start = i;
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
            let is_float = i + 1 < bytes.len() && bytes[i] == b'.' && bytes[i + 1].is_ascii_digit();
            if is_float {
                i += 1;
                while i < bytes.len() && bytes[i].is_ascii_digit() {
                    i += 1;
                }
            }
            // exponents, `_` separators, `0x…` and ranges are rhai's business
            if i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_' || bytes[i] == b'.') {
                return None;
            }
            let digits = &text[start..i];
            tokens.push(if is_float { Token::Float(digits.parse().ok()?) } else { Token::Int(digits.parse().ok()?) });
        } else {
            let op = OPERATORS.iter().find(|op| text[i..].starts_with(**op))?;
            // `//` and `/*` start comments, `**` is a power, `!` may start `!in`: leave them to rhai
            if matches!(*op, "/" | "*") && matches!(bytes.get(i + 1), Some(b'/' | b'*')) {
                return None;
            }
            // `--` and `++` are operators rhai refuses; do not read them as two signs
            if (*op == "-" && bytes.get(i + 1) == Some(&b'-')) || (*op == "+" && bytes.get(i + 1) == Some(&b'+')) {
                return None;
            }
            tokens.push(Token::Op(op));
            i += op.len();
        }
    }
    Some(tokens)
}

struct Parser<'a, 'r> {
    tokens: Vec<Token<'a>>,
    at: usize,
    resolve: &'r dyn Fn(&str) -> Option<u32>,
}

/// Binding powers, rhai's order: `||` < `&&` < `==` `!=` < `<` `<=` `>` `>=` < `+` `-` < `*` `/` `%`.
fn binding_power(op: &str) -> Option<u8> {
    Some(match op {
        "||" => 1,
        "&&" => 2,
        "==" | "!=" => 3,
        "<" | "<=" | ">" | ">=" => 4,
        "+" | "-" => 5,
        "*" | "/" | "%" => 6,
        _ => return None,
    })
}

impl<'a, 'r> Parser<'a, 'r> {
    fn new(text: &'a str, resolve: &'r dyn Fn(&str) -> Option<u32>) -> Option<Parser<'a, 'r>> {
        Some(Parser { tokens: tokenize(text)?, at: 0, resolve })
    }

    fn peek(&self) -> Option<&Token<'a>> {
        self.tokens.get(self.at)
    }

    fn at_end(&self) -> bool {
        self.at == self.tokens.len()
    }

    fn eat(&mut self, op: &str) -> bool {
        if matches!(self.peek(), Some(Token::Op(o)) if *o == op) {
            self.at += 1;
            return true;
        }
        false
    }

    fn next(&mut self) -> Option<Token<'a>> {
        let token = self.tokens.get(self.at).cloned();
        self.at += 1;
        token
    }

    /// Precedence climbing; comparisons do not chain (`a < b < c` is rhai's to reject).
    fn expr(&mut self, min: u8) -> Option<Expr> {
        let mut lhs = self.unary()?;
        while let Some(Token::Op(op)) = self.peek().cloned() {
            let Some(power) = binding_power(op) else { break };
            if power <= min {
                break;
            }
            self.at += 1;
            let rhs = self.expr(power)?;
            if matches!(power, 3 | 4) {
                if let Some(Token::Op(next)) = self.peek() {
                    if binding_power(next) == Some(power) {
                        return None;
                    }
                }
            }
            // rhai refuses a number literal as an operand of `&&` and `||` when it compiles
            let number = |e: &Expr| matches!(e, Expr::Const(Value::Int(_) | Value::Float(_)));
            if matches!(op, "&&" | "||") && (number(&lhs) || number(&rhs)) {
                return None;
            }
            lhs = match op {
                "&&" => Expr::And(Box::new(lhs), Box::new(rhs)),
                "||" => Expr::Or(Box::new(lhs), Box::new(rhs)),
                _ => Expr::Bin(bin_op(op)?, Box::new(lhs), Box::new(rhs)),
            };
        }
        Some(lhs)
    }

    fn unary(&mut self) -> Option<Expr> {
        match self.next()? {
            Token::Op("!") => Some(Expr::Not(Box::new(self.unary()?))),
            Token::Op("-") => match self.peek() {
                // `-5` is a literal in rhai, so `-9223372036854775808` is not an overflow there
                Some(Token::Int(_) | Token::Float(_)) => match self.next()? {
                    Token::Int(i) => Some(Expr::Const(Value::Int(-i))),
                    Token::Float(f) => Some(Expr::Const(Value::Float(-f))),
                    Token::Name(_) | Token::Op(_) => None,
                },
                // rhai folds the sign into a constant operand when it parses
                _ => match self.unary()? {
                    Expr::Const(Value::Int(i)) => Some(Expr::Const(Value::Int(i.checked_neg()?))),
                    Expr::Const(Value::Float(f)) => Some(Expr::Const(Value::Float(-f))),
                    other @ (Expr::Const(Value::Bool(_))
                    | Expr::Slot(_)
                    | Expr::Not(_)
                    | Expr::Neg(_)
                    | Expr::Bin(..)
                    | Expr::And(..)
                    | Expr::Or(..)) => Some(Expr::Neg(Box::new(other))),
                },
            },
            Token::Op("(") => {
                let inner = self.expr(0)?;
                self.eat(")").then_some(inner)
            }
            Token::Int(i) => Some(Expr::Const(Value::Int(i))),
            Token::Float(f) => Some(Expr::Const(Value::Float(f))),
            Token::Name("true") => Some(Expr::Const(Value::Bool(true))),
            Token::Name("false") => Some(Expr::Const(Value::Bool(false))),
            Token::Name(name) => {
                // a call or a method, `x.y`, `x[0]`: rhai's
                if matches!(self.peek(), Some(Token::Op("("))) {
                    return None;
                }
                (self.resolve)(name).map(Expr::Slot)
            }
            Token::Op(_) => None,
        }
    }

    fn stmts(&mut self) -> Option<Vec<Stmt>> {
        let mut stmts = Vec::new();
        while let Some(token) = self.peek() {
            if *token == Token::Op("}") {
                break;
            }
            if self.eat(";") {
                continue;
            }
            stmts.push(self.stmt()?);
        }
        Some(stmts)
    }

    fn block(&mut self) -> Option<Vec<Stmt>> {
        if !self.eat("{") {
            return None;
        }
        let stmts = self.stmts()?;
        self.eat("}").then_some(stmts)
    }

    fn stmt(&mut self) -> Option<Stmt> {
        match self.next()? {
            Token::Name("if") => {
                let cond = self.expr(0)?;
                let then = self.block()?;
                let otherwise = if matches!(self.peek(), Some(Token::Name("else"))) {
                    self.at += 1;
                    if matches!(self.peek(), Some(Token::Name("if"))) {
                        vec![self.stmt()?]
                    } else {
                        self.block()?
                    }
                } else {
                    Vec::new()
                };
                Some(Stmt::If(cond, then, otherwise))
            }
            Token::Name(name) if !matches!(name, "let" | "const" | "else" | "true" | "false") => {
                let slot = (self.resolve)(name)?;
                let op = match self.next()? {
                    Token::Op(op @ ("=" | "+=" | "-=" | "*=")) => op,
                    Token::Name(_) | Token::Int(_) | Token::Float(_) | Token::Op(_) => return None,
                };
                let value = self.expr(0)?;
                let value = match op {
                    "+=" => Expr::Bin(BinOp::Add, Box::new(Expr::Slot(slot)), Box::new(value)),
                    "-=" => Expr::Bin(BinOp::Sub, Box::new(Expr::Slot(slot)), Box::new(value)),
                    "*=" => Expr::Bin(BinOp::Mul, Box::new(Expr::Slot(slot)), Box::new(value)),
                    _ => value,
                };
                // a statement ends with `;`, or is the last one before `}` or the end
                if !(self.eat(";") || matches!(self.peek(), None | Some(Token::Op("}")))) {
                    return None;
                }
                Some(Stmt::Assign(slot, value))
            }
            Token::Name(_) | Token::Int(_) | Token::Float(_) | Token::Op(_) => None,
        }
    }
}

fn bin_op(op: &str) -> Option<BinOp> {
    Some(match op {
        "+" => BinOp::Add,
        "-" => BinOp::Sub,
        "*" => BinOp::Mul,
        "/" => BinOp::Div,
        "%" => BinOp::Rem,
        "==" => BinOp::Eq,
        "!=" => BinOp::Ne,
        "<" => BinOp::Lt,
        "<=" => BinOp::Le,
        ">" => BinOp::Gt,
        ">=" => BinOp::Ge,
        _ => return None,
    })
}
