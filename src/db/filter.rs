//! The `--where` filter: a small language we parse ourselves, so no SQL text from the user
//! reaches SQLite. Grammar:
//!
//! ```text
//! expr  := and ("or" and)*
//! and   := unary ("and" unary)*
//! unary := "not" unary | "(" expr ")" | name op number
//! op    := < | <= | > | >= | = | == | != | <>
//! name  := a metric (stability, mngf, epsilon-l1, ...) or a grasp column:
//!          contacts, feasible (1 or 0, or true/false), violation, rank, run, seed
//! ```
//!
//! A comparison on a metric that a grasp lacks, or whose value is undefined, is false, and
//! `not X` holds where every metric `X` names is defined and `X` is false. Names become bound
//! integer ids or whitelisted columns, numbers bound parameters: no user text reaches SQL.
//! Each comparison is one range of an index; `and`, `or`, `not` are set operations on ids.
//!
//! ```
//! use graspswarm::db::Filter;
//! let f = Filter::parse("mngf < 2 and (stability <= 0.1 or not contacts < 4)").unwrap();
//! assert_eq!(f.names(), vec!["mngf", "stability", "contacts"]);
//! assert!(Filter::parse("mngf < 2; DROP TABLE grasps").is_err());
//! ```

use crate::error::{Error, Result};

/// A comparison operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `=`
    Eq,
    /// `!=`
    Ne,
}

impl Op {
    pub(crate) fn sql(self) -> &'static str {
        match self {
            Op::Lt => "<",
            Op::Le => "<=",
            Op::Gt => ">",
            Op::Ge => ">=",
            Op::Eq => "=",
            Op::Ne => "<>",
        }
    }
}

/// A parsed filter.
#[derive(Debug, Clone, PartialEq)]
pub enum Filter {
    /// `name op value`.
    Compare(String, Op, f64),
    /// Both.
    And(Box<Filter>, Box<Filter>),
    /// Either.
    Or(Box<Filter>, Box<Filter>),
    /// Negation.
    Not(Box<Filter>),
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Name(String),
    Num(f64),
    Op(Op),
    And,
    Or,
    Not,
    Open,
    Close,
}

fn lex(text: &str) -> std::result::Result<Vec<(usize, Tok)>, String> {
    let b: Vec<char> = text.chars().collect();
    let mut i = 0;
    let mut out = Vec::new();
    while i < b.len() {
        let c = b[i];
        let start = i;
        if c.is_whitespace() {
            i += 1;
        } else if c == '(' || c == ')' {
            out.push((start, if c == '(' { Tok::Open } else { Tok::Close }));
            i += 1;
        } else if "<>=!".contains(c) {
            let two: String = b[i..(i + 2).min(b.len())].iter().collect();
            let (op, n) = match two.as_str() {
                "<=" => (Op::Le, 2),
                ">=" => (Op::Ge, 2),
                "==" => (Op::Eq, 2),
                "!=" | "<>" => (Op::Ne, 2),
                _ => match c {
                    '<' => (Op::Lt, 1),
                    '>' => (Op::Gt, 1),
                    '=' => (Op::Eq, 1),
                    _ => return Err(format!("unexpected '!' at {start}")),
                },
            };
            out.push((start, Tok::Op(op)));
            i += n;
        } else if c.is_ascii_digit() || c == '.' || c == '-' || c == '+' {
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_alphanumeric()
                    || b[i] == '.'
                    || ((b[i] == '-' || b[i] == '+') && matches!(b[i - 1], 'e' | 'E')))
            {
                i += 1;
            }
            let s: String = b[start..i].iter().collect();
            let v: f64 = s
                .parse()
                .map_err(|_| format!("'{s}' at {start} is not a number"))?;
            if !v.is_finite() {
                return Err(format!("'{s}' at {start} is not finite"));
            }
            out.push((start, Tok::Num(v)));
        } else if c.is_ascii_alphabetic() || c == '_' {
            i += 1;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == '_' || b[i] == '-') {
                i += 1;
            }
            let s: String = b[start..i].iter().collect::<String>().to_ascii_lowercase();
            out.push((
                start,
                match s.as_str() {
                    "and" => Tok::And,
                    "or" => Tok::Or,
                    "not" => Tok::Not,
                    "true" => Tok::Num(1.0),
                    "false" => Tok::Num(0.0),
                    _ => Tok::Name(s),
                },
            ));
        } else {
            return Err(format!("unexpected '{c}' at {start}"));
        }
    }
    Ok(out)
}

struct Parser {
    toks: Vec<(usize, Tok)>,
    pos: usize,
    len: usize,
}

impl Parser {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos).map(|t| &t.1)
    }
    fn at(&self) -> usize {
        self.toks.get(self.pos).map_or(self.len, |t| t.0)
    }
    fn next(&mut self) -> Option<Tok> {
        let t = self.toks.get(self.pos).map(|t| t.1.clone());
        self.pos += 1;
        t
    }
    fn expr(&mut self) -> std::result::Result<Filter, String> {
        let mut l = self.and()?;
        while self.peek() == Some(&Tok::Or) {
            self.pos += 1;
            l = Filter::Or(Box::new(l), Box::new(self.and()?));
        }
        Ok(l)
    }
    fn and(&mut self) -> std::result::Result<Filter, String> {
        let mut l = self.unary()?;
        while self.peek() == Some(&Tok::And) {
            self.pos += 1;
            l = Filter::And(Box::new(l), Box::new(self.unary()?));
        }
        Ok(l)
    }
    fn unary(&mut self) -> std::result::Result<Filter, String> {
        let at = self.at();
        match self.next() {
            Some(Tok::Not) => Ok(Filter::Not(Box::new(self.unary()?))),
            Some(Tok::Open) => {
                let e = self.expr()?;
                match self.next() {
                    Some(Tok::Close) => Ok(e),
                    _ => Err(format!("missing ')' for the '(' at {at}")),
                }
            }
            Some(Tok::Name(n)) => {
                let at = self.at();
                let Some(Tok::Op(op)) = self.next() else {
                    return Err(format!(
                        "expected a comparison (<, <=, >, >=, =, !=) at {at}"
                    ));
                };
                let at = self.at();
                match self.next() {
                    Some(Tok::Num(v)) => Ok(Filter::Compare(n, op, v)),
                    _ => Err(format!("expected a number at {at}")),
                }
            }
            Some(Tok::Num(_)) => Err(format!(
                "a comparison starts with a name, as in 'mngf < 2' (at {at})"
            )),
            None => Err("unexpected end of the filter".into()),
            Some(_) => Err(format!("unexpected token at {at}")),
        }
    }
}

/// Grasp columns a filter may name, with the SQL they stand for.
pub const COLUMNS: &[(&str, &str)] = &[
    ("contacts", "g.n_contacts"),
    ("feasible", "g.feasible"),
    ("violation", "g.violation"),
    ("rank", "g.pareto_rank"),
    ("run", "g.run_id"),
    ("seed", "r.seed"),
];

impl Filter {
    /// Parse filter text.
    pub fn parse(text: &str) -> Result<Filter> {
        let bad = |reason: String| Error::Filter {
            filter: text.to_string(),
            reason,
        };
        let toks = lex(text).map_err(bad)?;
        if toks.is_empty() {
            return Err(bad("empty filter".into()));
        }
        let mut p = Parser {
            toks,
            pos: 0,
            len: text.len(),
        };
        let f = p.expr().map_err(bad)?;
        if p.pos < p.toks.len() {
            return Err(bad(format!(
                "unexpected text at {} (join conditions with 'and' or 'or')",
                p.at()
            )));
        }
        Ok(f)
    }

    /// The names it uses, in order of first appearance.
    pub fn names(&self) -> Vec<&str> {
        let mut v = Vec::new();
        self.collect_names(&mut v);
        v
    }

    fn collect_names<'a>(&'a self, v: &mut Vec<&'a str>) {
        match self {
            Filter::Compare(n, _, _) => {
                if !v.contains(&n.as_str()) {
                    v.push(n);
                }
            }
            Filter::And(a, b) | Filter::Or(a, b) => {
                a.collect_names(v);
                b.collect_names(v);
            }
            Filter::Not(a) => a.collect_names(v),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precedence_and_errors() {
        let f = Filter::parse("a < 1 or b > 2 and not c = 3").unwrap();
        let want = Filter::Or(
            Box::new(Filter::Compare("a".into(), Op::Lt, 1.0)),
            Box::new(Filter::And(
                Box::new(Filter::Compare("b".into(), Op::Gt, 2.0)),
                Box::new(Filter::Not(Box::new(Filter::Compare(
                    "c".into(),
                    Op::Eq,
                    3.0,
                )))),
            )),
        );
        assert_eq!(f, want);
        assert_eq!(
            Filter::parse("epsilon-l1 >= -1.5e-3").unwrap(),
            Filter::Compare("epsilon-l1".into(), Op::Ge, -1.5e-3)
        );
        for bad in [
            "",
            "mngf <",
            "mngf 2",
            "(mngf < 2",
            "mngf < 2 stability < 1",
            "2 < mngf",
            "mngf < 'x'",
            "mngf < 1; drop table grasps",
            "mngf < nan",
        ] {
            let e = Filter::parse(bad).unwrap_err().to_string();
            assert!(e.contains("filter"), "{bad}: {e}");
        }
    }
}
