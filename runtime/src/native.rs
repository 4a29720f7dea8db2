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

/// A compiled expression or script: flat code for a small stack machine, so evaluating
/// it is a loop over one array, without recursion or pointer chasing.
#[derive(Debug, Clone, PartialEq)]
pub struct Native {
    code: Vec<Ins>,
}

/// One instruction. Jumps are absolute indices into the code.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Ins {
    Const(Value),
    Slot(u32),
    Not,
    Neg,
    Bin(BinOp),
    /// `&&`: the top must be a bool; `false` stays and jumps, `true` is popped.
    AndJump(u32),
    /// `||`: the top must be a bool; `true` stays and jumps, `false` is popped.
    OrJump(u32),
    /// The top must be a bool.
    CheckBool,
    /// Pops a bool; jumps when it is false.
    JumpIfFalse(u32),
    Jump(u32),
    /// Pops a value and writes it to a slot.
    Store(u32),
}

/// At most this many writes per script run; longer scripts go to rhai.
const MAX_WRITES: usize = 8;

/// Reads of local slots during one evaluation.
pub trait Slots {
    fn read(&self, slot: u32) -> Option<Value>;
}

/// Deepest stack the machine keeps; deeper expressions go to rhai.
const STACK: usize = 8;

impl Native {
    /// Compiles an expression; `None` when it is outside the fast path. `resolve` gives
    /// the local slot of a name, `None` for anything else (`global`, `clock`, functions).
    pub fn expression(text: &str, resolve: &dyn Fn(&str) -> Option<u32>) -> Option<Native> {
        let mut parser = Parser::new(text, resolve)?;
        let expr = parser.expr(0)?;
        if !parser.at_end() {
            return None;
        }
        let mut lower = Lower::default();
        lower.expr(&expr);
        lower.finish()
    }

    /// Compiles statements; `None` when they are outside the fast path.
    pub fn script(text: &str, resolve: &dyn Fn(&str) -> Option<u32>) -> Option<Native> {
        let mut parser = Parser::new(text, resolve)?;
        let stmts = parser.stmts()?;
        if !parser.at_end() || count_assignments(&stmts) > MAX_WRITES {
            return None;
        }
        let mut lower = Lower::default();
        lower.stmts(&stmts);
        lower.finish()
    }

    /// Evaluates an expression: `None` means "ask rhai".
    #[inline]
    pub fn eval<S: Slots>(&self, slots: &S) -> Option<Value> {
        let mut none = Vec::new();
        execute(&self.code, slots, &mut none)
    }

    /// Runs a script; on success returns the writes to apply, in order. `None` means
    /// "ask rhai", and nothing was written.
    pub fn run<S: Slots>(&self, slots: &S, writes: &mut Vec<Write>) -> Option<()> {
        writes.clear();
        execute(&self.code, slots, writes).map(|_| ())
    }
}

/// A write a script made: to which slot, and the value as a tag and its bits. Kept as
/// scalars, like the stack below: values moved through memory as 16-byte blocks right
/// after being stored in two halves stall the CPU (store forwarding), which measured as
/// most of a W4 leaf.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Write {
    pub slot: u32,
    tag: u8,
    bits: u64,
}

impl Write {
    pub fn value(&self) -> Value {
        from_parts(self.tag, self.bits)
    }
}

const INT: u8 = 0;
const FLOAT: u8 = 1;
const BOOL: u8 = 2;

#[inline]
fn parts(value: Value) -> (u8, u64) {
    match value {
        Value::Int(i) => (INT, i as u64),
        Value::Float(f) => (FLOAT, f.to_bits()),
        Value::Bool(b) => (BOOL, u64::from(b)),
    }
}

#[inline]
fn from_parts(tag: u8, bits: u64) -> Value {
    match tag {
        INT => Value::Int(bits as i64),
        FLOAT => Value::Float(f64::from_bits(bits)),
        _ => Value::Bool(bits != 0),
    }
}

/// The machine's stack, as tags and bits in two arrays.
struct Stack {
    tags: [u8; STACK],
    bits: [u64; STACK],
    len: usize,
}

impl Stack {
    #[inline]
    fn push(&mut self, value: Value) -> Option<()> {
        let (tag, bits) = parts(value);
        *self.tags.get_mut(self.len)? = tag;
        *self.bits.get_mut(self.len)? = bits;
        self.len += 1;
        Some(())
    }

    #[inline]
    fn pop(&mut self) -> Option<Value> {
        self.len = self.len.checked_sub(1)?;
        Some(from_parts(*self.tags.get(self.len)?, *self.bits.get(self.len)?))
    }

    #[inline]
    fn top(&self) -> Option<Value> {
        let at = self.len.checked_sub(1)?;
        Some(from_parts(*self.tags.get(at)?, *self.bits.get(at)?))
    }

    #[inline]
    fn bool_on_top(&self) -> Option<bool> {
        let at = self.len.checked_sub(1)?;
        (*self.tags.get(at)? == BOOL).then(|| self.bits.get(at).is_some_and(|b| *b != 0))
    }
}

/// Runs code; the value left on top of the stack, if any (`Bool(true)` for scripts that
/// leave none).
#[inline]
fn execute<S: Slots>(code: &[Ins], slots: &S, writes: &mut Vec<Write>) -> Option<Value> {
    let mut stack = Stack { tags: [0; STACK], bits: [0; STACK], len: 0 };
    let mut pc = 0_usize;
    while let Some(ins) = code.get(pc) {
        pc += 1;
        match *ins {
            Ins::Const(value) => stack.push(value)?,
            Ins::Slot(slot) => {
                let value = match writes.iter().rev().find(|w| w.slot == slot) {
                    Some(write) => write.value(),
                    None => slots.read(slot)?,
                };
                stack.push(value)?;
            }
            Ins::Not => {
                let b = stack.bool_on_top()?;
                stack.pop()?;
                stack.push(Value::Bool(!b))?;
            }
            Ins::Neg => {
                let value = match stack.pop()? {
                    Value::Int(i) => Value::Int(i.checked_neg()?),
                    Value::Float(f) => Value::Float(-f),
                    Value::Bool(_) => return None,
                };
                stack.push(value)?;
            }
            Ins::Bin(op) => {
                let b = stack.pop()?;
                let a = stack.pop()?;
                stack.push(binary(op, a, b)?)?;
            }
            Ins::AndJump(target) | Ins::OrJump(target) => {
                let b = stack.bool_on_top()?;
                let stop = if matches!(ins, Ins::AndJump(_)) { !b } else { b };
                if stop {
                    pc = target as usize;
                } else {
                    stack.pop()?;
                }
            }
            Ins::CheckBool => {
                stack.bool_on_top()?;
            }
            Ins::JumpIfFalse(target) => {
                let b = stack.bool_on_top()?;
                stack.pop()?;
                if !b {
                    pc = target as usize;
                }
            }
            Ins::Jump(target) => pc = target as usize,
            Ins::Store(slot) => {
                let (tag, bits) = parts(stack.pop()?);
                if writes.len() >= MAX_WRITES {
                    return None;
                }
                writes.push(Write { slot, tag, bits });
            }
        }
    }
    Some(if stack.len > 0 { stack.top()? } else { Value::Bool(true) })
}

/// Turns the parsed form into code, tracking the stack depth.
#[derive(Default)]
struct Lower {
    code: Vec<Ins>,
    depth: usize,
    deepest: usize,
}

impl Lower {
    fn emit(&mut self, ins: Ins, depth_change: isize) {
        self.code.push(ins);
        self.depth = self.depth.saturating_add_signed(depth_change);
        self.deepest = self.deepest.max(self.depth);
    }

    fn here(&self) -> u32 {
        self.code.len() as u32
    }

    fn patch(&mut self, at: usize) {
        let target = self.here();
        if let Some(Ins::AndJump(t) | Ins::OrJump(t) | Ins::JumpIfFalse(t) | Ins::Jump(t)) = self.code.get_mut(at) {
            *t = target;
        }
    }

    fn expr(&mut self, expr: &Expr) {
        match expr {
            Expr::Const(value) => self.emit(Ins::Const(*value), 1),
            Expr::Slot(slot) => self.emit(Ins::Slot(*slot), 1),
            Expr::Not(inner) => {
                self.expr(inner);
                self.emit(Ins::Not, 0);
            }
            Expr::Neg(inner) => {
                self.expr(inner);
                self.emit(Ins::Neg, 0);
            }
            Expr::Bin(op, a, b) => {
                self.expr(a);
                self.expr(b);
                self.emit(Ins::Bin(*op), -1);
            }
            Expr::And(a, b) | Expr::Or(a, b) => {
                self.expr(a);
                let jump = self.code.len();
                self.emit(if matches!(expr, Expr::And(..)) { Ins::AndJump(0) } else { Ins::OrJump(0) }, -1);
                self.expr(b);
                self.emit(Ins::CheckBool, 0);
                self.patch(jump);
            }
        }
    }

    fn stmts(&mut self, stmts: &[Stmt]) {
        for stmt in stmts {
            match stmt {
                Stmt::Assign(slot, value) => {
                    self.expr(value);
                    self.emit(Ins::Store(*slot), -1);
                }
                Stmt::If(cond, then, otherwise) => {
                    self.expr(cond);
                    let to_else = self.code.len();
                    self.emit(Ins::JumpIfFalse(0), -1);
                    self.stmts(then);
                    if otherwise.is_empty() {
                        self.patch(to_else);
                    } else {
                        let to_end = self.code.len();
                        self.emit(Ins::Jump(0), 0);
                        self.patch(to_else);
                        self.stmts(otherwise);
                        self.patch(to_end);
                    }
                }
            }
        }
    }

    fn finish(self) -> Option<Native> {
        (self.deepest <= STACK).then_some(Native { code: self.code })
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
            BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => Bool(compare(op, x, y)?),
        },
        (Bool(x), Bool(y)) => match op {
            BinOp::Eq | BinOp::Ne => Bool(compare(op, x, y)?),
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
                BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => Bool(compare(op, x, y)?),
            }
        }
        (Bool(_), Int(_) | Float(_)) | (Int(_) | Float(_), Bool(_)) => return None,
    })
}

/// A comparison of two values of one type; `None` for an arithmetic operator.
#[inline(always)]
fn compare<T: PartialOrd>(op: BinOp, x: T, y: T) -> Option<bool> {
    Some(match op {
        BinOp::Eq => x == y,
        BinOp::Ne => x != y,
        BinOp::Lt => x < y,
        BinOp::Le => x <= y,
        BinOp::Gt => x > y,
        BinOp::Ge => x >= y,
        BinOp::Add | BinOp::Sub | BinOp::Mul | BinOp::Div | BinOp::Rem => return None,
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
