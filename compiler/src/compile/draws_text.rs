//! The draws of the Monte Carlo fallback in the compiled-program file (`coco-program 2`): not the 0/1
//! columns themselves (N values per sampled comparison) but their specification, from which the reader
//! draws the very same columns again (one seeded ChaCha8 stream, the variables in file order):
//!
//! ```text
//! draws <n_samples> <seed>
//! draw-var normal <mu> <sigma> <name> | uniform <lo> <hi> <name> | beta <a> <b> <name> | exponential <rate> <name>
//! draw-compare <op> <lhs> <rhs>
//! ```
//!
//! A comparison's sides are arithmetic terms in prefix notation, one token per node: `i:<integer>`,
//! `f:<float>`, `v:<k>` (the k-th `draw-var`), `a:<atom>`, and `c:<arity>:<functor>` followed by its
//! arguments, so the tokens delimit themselves. Names escape `%`, spaces and line breaks as `%XX`.
//! Floats are in Rust's shortest round-trip form, so a round trip is exact. The k-th `draw-compare` is the
//! input column just after the map inputs plus k, as in the circuit the compiler wrote.

use super::montecarlo::{DrawTerm, SampleSpec, SampledComparison, SampledDist, SampledVar};
use coco_grammar::ast::CompareOp;
use std::fmt::Write;

/// Draws times sampled variables and comparisons a file may ask for (so a damaged count is an error,
/// not an allocation the machine cannot make).
const MAX_DRAWN_VALUES: usize = 200_000_000;

/// The `draws`, `draw-var` and `draw-compare` lines of a specification.
pub(super) fn spec_text(spec: &SampleSpec) -> String {
    let mut out = format!("draws {} {}\n", spec.n_samples, spec.seed);
    for var in &spec.variables {
        let dist = match var.dist {
            SampledDist::Normal(mu, sigma) => format!("normal {mu:?} {sigma:?}"),
            SampledDist::Uniform(lo, hi) => format!("uniform {lo:?} {hi:?}"),
            SampledDist::Beta(a, b) => format!("beta {a:?} {b:?}"),
            SampledDist::Exponential(rate) => format!("exponential {rate:?}"),
        };
        let _ = writeln!(out, "draw-var {dist} {}", escape(&var.name));
    }
    for comparison in &spec.comparisons {
        let mut tokens = Vec::new();
        term_tokens(&comparison.lhs, &mut tokens);
        term_tokens(&comparison.rhs, &mut tokens);
        let _ = writeln!(
            out,
            "draw-compare {} {}",
            comparison.op.as_str(),
            tokens.join(" ")
        );
    }
    out
}

fn term_tokens(term: &DrawTerm, out: &mut Vec<String>) {
    // Explicit stack: the sides are shallow, but a file can be anything.
    let mut stack = vec![term];
    while let Some(term) = stack.pop() {
        match term {
            DrawTerm::Int(value) => out.push(format!("i:{value}")),
            DrawTerm::Float(value) => out.push(format!("f:{value:?}")),
            DrawTerm::Var(k) => out.push(format!("v:{k}")),
            DrawTerm::Atom(name) => out.push(format!("a:{}", escape(name))),
            DrawTerm::Call(name, args) => {
                out.push(format!("c:{}:{}", args.len(), escape(name)));
                stack.extend(args.iter().rev());
            }
        }
    }
}

/// The specification being read, line by line.
#[derive(Default)]
pub(super) struct SpecReader {
    spec: Option<SampleSpec>,
}

impl SpecReader {
    /// Reads one line whose first word is `draws`, `draw-var` or `draw-compare`; `Ok(false)` for any
    /// other line.
    pub(super) fn line(&mut self, line: &str, number: usize) -> Result<bool, String> {
        let mut words = line.split(' ');
        match words.next() {
            Some("draws") => {
                if self.spec.is_some() {
                    return Err(format!("line {number}: a second `draws` line"));
                }
                let n_samples: usize = parse(words.next(), number, "a number of draws")?;
                let seed: u64 = parse(words.next(), number, "a seed")?;
                if n_samples == 0 || n_samples > MAX_DRAWN_VALUES {
                    return Err(format!(
                        "line {number}: {n_samples} draws (1 to {MAX_DRAWN_VALUES})"
                    ));
                }
                self.spec = Some(SampleSpec {
                    n_samples,
                    seed,
                    variables: Vec::new(),
                    comparisons: Vec::new(),
                });
            }
            Some("draw-var") => {
                let spec = self.open(number)?;
                let kind = words.next().unwrap_or("");
                let mut param = |what| parse::<f64>(words.next(), number, what);
                let dist = match kind {
                    "normal" => SampledDist::Normal(param("a mean")?, param("a sigma")?),
                    "uniform" => {
                        SampledDist::Uniform(param("a lower bound")?, param("an upper bound")?)
                    }
                    "beta" => SampledDist::Beta(param("a shape")?, param("a shape")?),
                    "exponential" => SampledDist::Exponential(param("a rate")?),
                    other => return Err(format!("line {number}: unknown distribution `{other}`")),
                };
                let name = unescape(&words.collect::<Vec<_>>().join(" "));
                spec.variables.push(SampledVar { name, dist });
            }
            Some("draw-compare") => {
                let spec = self.open(number)?;
                let op_text = words.next().unwrap_or("");
                let op = CompareOp::parse(op_text)
                    .ok_or_else(|| format!("line {number}: `{op_text}` is not a comparison"))?;
                let tokens: Vec<&str> = words.collect();
                let mut at = 0;
                let n_vars = spec.variables.len();
                let lhs = read_term(&tokens, &mut at, n_vars, number)?;
                let rhs = read_term(&tokens, &mut at, n_vars, number)?;
                if at != tokens.len() {
                    return Err(format!(
                        "line {number}: text after the comparison's right side"
                    ));
                }
                spec.comparisons.push(SampledComparison { op, lhs, rhs });
            }
            _ => return Ok(false),
        }
        if let Some(spec) = &self.spec {
            let values = spec
                .n_samples
                .saturating_mul(spec.variables.len() + spec.comparisons.len());
            if values > MAX_DRAWN_VALUES {
                return Err(format!(
                    "line {number}: the draws need {values} values, more than {MAX_DRAWN_VALUES}"
                ));
            }
        }
        Ok(true)
    }

    fn open(&mut self, number: usize) -> Result<&mut SampleSpec, String> {
        self.spec
            .as_mut()
            .ok_or_else(|| format!("line {number}: a draw line before the `draws` line"))
    }

    pub(super) fn finish(self) -> Option<SampleSpec> {
        self.spec
    }
}

/// One prefix term from `tokens[*at..]`, iteratively (a file may nest without end).
fn read_term(
    tokens: &[&str],
    at: &mut usize,
    n_vars: usize,
    number: usize,
) -> Result<DrawTerm, String> {
    // Each open call: its name, its arity, and the arguments read so far.
    let mut open: Vec<(String, usize, Vec<DrawTerm>)> = Vec::new();
    loop {
        let token = tokens
            .get(*at)
            .ok_or_else(|| format!("line {number}: a comparison side ends too early"))?;
        *at += 1;
        let bad = || format!("line {number}: cannot read the term token `{token}`");
        let (kind, rest) = token.split_once(':').ok_or_else(bad)?;
        let mut done = match kind {
            "i" => DrawTerm::Int(rest.parse().map_err(|_| bad())?),
            "f" => DrawTerm::Float(rest.parse().map_err(|_| bad())?),
            "v" => {
                let k: usize = rest.parse().map_err(|_| bad())?;
                if k >= n_vars {
                    return Err(format!("line {number}: `v:{k}` names no `draw-var`"));
                }
                DrawTerm::Var(k)
            }
            "a" => DrawTerm::Atom(unescape(rest)),
            "c" => {
                let (arity, name) = rest.split_once(':').ok_or_else(bad)?;
                let arity: usize = arity.parse().map_err(|_| bad())?;
                if arity > tokens.len() {
                    return Err(bad());
                }
                if arity > 0 {
                    open.push((unescape(name), arity, Vec::with_capacity(arity)));
                    continue;
                }
                DrawTerm::Call(unescape(name), Vec::new())
            }
            _ => return Err(bad()),
        };
        // Close every call the finished term completes.
        loop {
            let Some((_, arity, args)) = open.last_mut() else {
                return Ok(done);
            };
            args.push(done);
            if args.len() < *arity {
                break;
            }
            let Some((name, _, args)) = open.pop() else {
                return Err(bad());
            };
            done = DrawTerm::Call(name, args);
        }
    }
}

fn parse<T: std::str::FromStr>(word: Option<&str>, number: usize, what: &str) -> Result<T, String> {
    word.and_then(|w| w.parse().ok())
        .ok_or_else(|| format!("line {number}: expected {what}"))
}

fn escape(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for c in name.chars() {
        if matches!(c, '%' | ' ' | '\n' | '\r' | '\t') {
            let _ = write!(out, "%{:02X}", c as u32);
        } else {
            out.push(c);
        }
    }
    out
}

fn unescape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(idx) = rest.find('%') {
        out.push_str(&rest[..idx]);
        let code = rest
            .get(idx + 1..idx + 3)
            .and_then(|hex| u8::from_str_radix(hex, 16).ok());
        match code {
            Some(byte) => {
                out.push(char::from(byte));
                rest = &rest[idx + 3..];
            }
            None => {
                out.push('%');
                rest = &rest[idx + 1..];
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> SampleSpec {
        let product = DrawTerm::Call(
            "*".to_string(),
            vec![
                DrawTerm::Var(0),
                DrawTerm::Call("sqrt".to_string(), vec![DrawTerm::Var(1)]),
            ],
        );
        SampleSpec {
            n_samples: 500,
            seed: 7,
            variables: vec![
                SampledVar {
                    name: "x(a b)%".to_string(),
                    dist: SampledDist::Normal(0.0, 1.5),
                },
                SampledVar {
                    name: "y".to_string(),
                    dist: SampledDist::Uniform(-1e-300, 2.0),
                },
            ],
            comparisons: vec![
                SampledComparison {
                    op: CompareOp::Gt,
                    lhs: product,
                    rhs: DrawTerm::Float(0.25),
                },
                SampledComparison {
                    op: CompareOp::Ne,
                    lhs: DrawTerm::Call("pi".to_string(), Vec::new()),
                    rhs: DrawTerm::Call("-".to_string(), vec![DrawTerm::Var(1), DrawTerm::Int(-3)]),
                },
            ],
        }
    }

    fn read(text: &str) -> Result<Option<SampleSpec>, String> {
        let mut reader = SpecReader::default();
        for (idx, line) in text.lines().enumerate() {
            if !reader.line(line, idx + 1)? {
                return Err(format!("line {}: not a draw line", idx + 1));
            }
        }
        Ok(reader.finish())
    }

    #[test]
    fn round_trips_and_draws_the_same_columns() {
        let spec = spec();
        let text = spec_text(&spec);
        assert_eq!(read(&text), Ok(Some(spec.clone())));
        let first = spec.draw().map(|table| table.columns);
        let again = read(&text)
            .ok()
            .flatten()
            .map(|spec| spec.draw().map(|table| table.columns));
        assert_eq!(again, Some(first.clone()));
        let columns = first.unwrap_or_default();
        assert_eq!(columns.len(), 2);
        assert!(columns.iter().all(|column| column.len() == 500));
    }

    #[test]
    fn reports_bad_lines() {
        let cases = [
            ("draw-var normal 0 1 x", "before the `draws` line"),
            ("draws 0 1", "0 draws"),
            ("draws 99999999999 1", "draws"),
            ("draws 10 1\ndraw-var cauchy 0 1 x", "unknown distribution"),
            ("draws 10 1\ndraw-compare < v:0 f:1", "names no `draw-var`"),
            ("draws 10 1\ndraw-compare < c:2:+ f:1", "ends too early"),
            ("draws 10 1\ndraw-compare < f:1 f:2 f:3", "text after"),
            ("draws 10 1\ndraw-compare ~ f:1 f:2", "not a comparison"),
            (
                "draws 10 1\ndraw-compare < c:99999999999:f f:1",
                "cannot read",
            ),
            ("draws 10 1\ndraws 10 1", "a second `draws`"),
        ];
        for (text, expected) in cases {
            let error = read(text).err().unwrap_or_default();
            assert!(error.contains(expected), "{text:?}: {error}");
        }
    }
}
