//! What the server knows about the language itself, apart from a file's symbols: hover text for the
//! distributions, the `~` and `::` operators and the directives (`doubt_feature`, `query`, `evidence`), and
//! the completion items that are not predicates: distribution names with their parameters as snippets, and
//! clause snippets (a probabilistic fact, a rule, a distributional clause, the directives).
//!
//! These words are not in the checker's symbol table (a distribution is part of a clause's syntax, not a
//! predicate), so hover finds them by lexing the document with the language's own lexer and taking the
//! token under the cursor: a name is a distribution only right after a `~`, a directive only when a `(`
//! follows it, so `normal` as an atom elsewhere or a predicate called `query_log` get no such hover.

use super::document::Document;
use coco_grammar::token::Tok;
use coco_grammar::Span;
use logos::Logos;
use lsp_types::{
    CompletionItem, CompletionItemKind, Documentation, Hover, HoverContents, InsertTextFormat,
    MarkupContent, MarkupKind, Position,
};

/// A distribution: its name, the snippet of its parameters, and what they mean.
pub struct Distribution {
    pub name: &'static str,
    pub parameters: &'static str,
    pub snippet: &'static str,
    pub doc: &'static str,
}

/// The four distributions of distributional clauses (docs/language.md, "Distributional clauses").
pub const DISTRIBUTIONS: &[Distribution] = &[
    Distribution {
        name: "normal",
        parameters: "normal(Mu, Sigma)",
        snippet: "normal(${1:Mu}, ${2:Sigma})",
        doc:
            "The normal (Gaussian) distribution with mean `Mu` and standard deviation `Sigma > 0`.",
    },
    Distribution {
        name: "uniform",
        parameters: "uniform(Lo, Hi)",
        snippet: "uniform(${1:Lo}, ${2:Hi})",
        doc: "The continuous uniform distribution on `[Lo, Hi]`, with `Lo < Hi`.",
    },
    Distribution {
        name: "beta",
        parameters: "beta(Alpha, Beta)",
        snippet: "beta(${1:Alpha}, ${2:Beta})",
        doc: "The beta distribution on `[0, 1]` with shape parameters `Alpha > 0` and `Beta > 0`.",
    },
    Distribution {
        name: "exponential",
        parameters: "exponential(Rate)",
        snippet: "exponential(${1:Rate})",
        doc: "The exponential distribution with `Rate > 0` (its mean is `1 / Rate`).",
    },
];

const TILDE_DOC: &str = "```coco\nHead ~ Distribution :- Body.\n```\n\n\
**distributional clause**: for every ground instance of `Head` whose body holds, `Head` is a continuous \
random variable with the given distribution (`normal`, `uniform`, `beta`, `exponential`). It is used in \
comparisons (`velocity(z) > 0.5`), whose probabilities are values of the distribution's CDF.";

const PROBABILITY_DOC: &str = "```coco\nP::Head :- Body.\n```\n\n\
**probability annotation**: `Head` holds with probability `P` (in `[0, 1]`) for every ground instance \
whose body holds, independently of every other probabilistic fact. `P1::a; P2::b.` is an annotated \
disjunction: at most one of its heads holds, with probabilities that add up to at most 1.";

const DIRECTIVE_DOCS: &[(&str, &str)] = &[
    (
        "doubt_feature",
        "```coco\ndoubt_feature(Name, Domain).\n```\n\n\
**doubt feature**: a property of the agent that the doubt model is conditioned on (a controller, a \
velocity, a heading). `Domain` is a categorical set `{a, b}` or a continuous range `[Lo, Hi]`; the value \
is given with `--theta` (`coco eval`, `coco doubt`) or `:theta` in the REPL.",
    ),
    (
        "query",
        "```coco\nquery(Atom).\n```\n\n**query**: ask for the probability of every ground instance of `Atom`.",
    ),
    (
        "evidence",
        "```coco\nevidence(Atom, true).\n```\n\n\
**evidence**: condition every query on `Atom` being true (or `false`); `evidence(Atom).` means true.",
    ),
];

/// Clause snippets offered by completion: label, detail, snippet body.
const CLAUSE_SNIPPETS: &[(&str, &str, &str)] = &[
    (
        "probabilistic fact",
        "P::fact.",
        "${1:0.5}::${2:fact}(${3:x}).$0",
    ),
    (
        "probabilistic rule",
        "P::head :- body.",
        "${1:0.5}::${2:head}(${3:X}) :- ${4:body}(${3:X}).$0",
    ),
    (
        "rule",
        "head :- body.",
        "${1:head}(${2:X}) :- ${3:body}(${2:X}).$0",
    ),
    (
        "distributional clause",
        "head ~ normal(Mu, Sigma).",
        "${1:head}(${2:x}) ~ ${3|normal,uniform,beta,exponential|}(${4:0.0}, ${5:1.0}).$0",
    ),
    (
        "constitution",
        "constitution(X, Agent) :- ...",
        "constitution(${1:X}, ${2:Agent}) :-\n    ${3:permits}(${1:X}, ${2:Agent}).$0",
    ),
    ("query", "query(Atom).", "query(${1:atom}).$0"),
    (
        "evidence",
        "evidence(Atom, true).",
        "evidence(${1:atom}, ${2|true,false|}).$0",
    ),
    (
        "doubt_feature",
        "doubt_feature(Name, Domain).",
        "doubt_feature(${1:controller}, {${2:tuning_0}, ${3:tuning_1}}).$0",
    ),
];

/// The document's tokens with their byte ranges (comments dropped, lexing errors skipped).
fn tokens(text: &str) -> Vec<(Tok, std::ops::Range<usize>)> {
    Tok::lexer(text)
        .spanned()
        .filter_map(|(token, range)| match token {
            Ok(Tok::Comment | Tok::DocComment(_)) | Err(_) => None,
            Ok(token) => Some((token, range)),
        })
        .collect()
}

/// The hover text of the language word under the cursor (a distribution after `~`, `~`, `::`, a
/// directive name followed by `(`), and the span it covers.
pub fn word_hover(document: &Document, position: Position) -> Option<Hover> {
    let offset = document.offset(position);
    let tokens = tokens(&document.text);
    // The token under the cursor, or the one just before it (a cursor right after a word).
    let idx = tokens
        .iter()
        .position(|(_, range)| range.start <= offset && offset < range.end)
        .or_else(|| {
            let before = offset.checked_sub(1)?;
            tokens
                .iter()
                .position(|(_, range)| range.start <= before && before < range.end)
        })?;
    let (token, range) = &tokens[idx];
    let previous = idx.checked_sub(1).map(|before| &tokens[before].0);
    let next = tokens.get(idx + 1).map(|(token, _)| token);
    let markdown = match token {
        Tok::Tilde => TILDE_DOC.to_string(),
        Tok::ProbSep => PROBABILITY_DOC.to_string(),
        Tok::Name(name) if previous == Some(&Tok::Tilde) => {
            let distribution = DISTRIBUTIONS.iter().find(|d| d.name == name)?;
            format!(
                "```coco\n{}\n```\n\n**{}**, a distribution: {}",
                distribution.parameters, distribution.name, distribution.doc
            )
        }
        Tok::Name(name) if next == Some(&Tok::LParen) => DIRECTIVE_DOCS
            .iter()
            .find(|(directive, _)| directive == name)
            .map(|(_, doc)| doc.to_string())?,
        _ => return None,
    };
    let span = Span::new(range.start, range.end);
    Some(Hover {
        contents: HoverContents::Markup(MarkupContent {
            kind: MarkupKind::Markdown,
            value: markdown,
        }),
        range: Some(document.range(span)),
    })
}

/// True when the last token before `offset` is `~` (possibly with a name being typed after it): the place
/// of a distribution.
pub fn after_tilde(document: &Document, offset: usize) -> bool {
    let before = document.text.get(..offset).unwrap_or("");
    let tokens = tokens(before);
    match tokens.as_slice() {
        [.., (Tok::Tilde, _)] => true,
        [.., (Tok::Tilde, _), (Tok::Name(_), range)] => range.end == before.len(),
        _ => false,
    }
}

fn snippet_item(label: &str, detail: &str, body: &str, sort: String) -> CompletionItem {
    CompletionItem {
        label: label.to_string(),
        kind: Some(CompletionItemKind::SNIPPET),
        detail: Some(detail.to_string()),
        insert_text: Some(body.to_string()),
        insert_text_format: Some(InsertTextFormat::SNIPPET),
        sort_text: Some(sort),
        ..CompletionItem::default()
    }
}

/// The distribution names as completion items (with their parameters as a snippet); first after a `~`
/// (their sort text `!` sorts before the predicates' `0`).
pub fn distribution_items(after_tilde: bool) -> Vec<CompletionItem> {
    DISTRIBUTIONS
        .iter()
        .map(|distribution| CompletionItem {
            documentation: Some(Documentation::MarkupContent(MarkupContent {
                kind: MarkupKind::Markdown,
                value: distribution.doc.to_string(),
            })),
            kind: Some(CompletionItemKind::CONSTRUCTOR),
            ..snippet_item(
                distribution.name,
                distribution.parameters,
                distribution.snippet,
                format!(
                    "{} {}",
                    if after_tilde { "!" } else { "4" },
                    distribution.name
                ),
            )
        })
        .collect()
}

/// The clause snippets, after the names.
pub fn clause_snippets() -> Vec<CompletionItem> {
    CLAUSE_SNIPPETS
        .iter()
        .map(|(label, detail, body)| snippet_item(label, detail, body, format!("5 {label}")))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use lsp_types::Uri;
    use std::str::FromStr;

    fn document(text: &str) -> Result<Document, String> {
        let uri = Uri::from_str("file:///t.coco").map_err(|error| error.to_string())?;
        Ok(Document::analyse(uri, text.to_string()))
    }

    fn hover_text(document: &Document, line: u32, character: u32) -> Option<String> {
        match word_hover(document, Position::new(line, character))?.contents {
            HoverContents::Markup(markup) => Some(markup.value),
            _ => None,
        }
    }

    #[test]
    fn words_are_recognised_only_in_their_place() -> Result<(), String> {
        let doc = document("v(z) ~ normal(0.3, 0.1).\n0.2::normal.\nquery(normal).\n")?;
        assert!(hover_text(&doc, 0, 5).is_some_and(|t| t.contains("distributional clause")));
        assert!(hover_text(&doc, 0, 9).is_some_and(|t| t.contains("standard deviation")));
        assert!(hover_text(&doc, 1, 3).is_some_and(|t| t.contains("probability annotation")));
        // `normal` as an atom is no distribution; `query(` is the directive.
        assert_eq!(hover_text(&doc, 1, 7), None);
        assert!(hover_text(&doc, 2, 2).is_some_and(|t| t.contains("**query**")));
        assert_eq!(hover_text(&doc, 2, 8), None);
        Ok(())
    }

    /// A snippet with its placeholders' defaults (`${1:x}` is `x`, `${2|a,b|}` is `a`, `$0` nothing).
    fn defaults(body: &str) -> String {
        let mut out = String::new();
        let mut rest = body;
        while let Some(start) = rest.find("${") {
            out.push_str(&rest[..start]);
            let inner = &rest[start + 2..];
            let end = inner.find('}').unwrap_or(inner.len());
            let placeholder = &inner[..end];
            let default = match placeholder.split_once(['|', ':']) {
                Some((_, choices)) if placeholder.contains('|') => choices
                    .trim_end_matches('|')
                    .split(',')
                    .next()
                    .unwrap_or(""),
                Some((_, default)) => default,
                None => "",
            };
            out.push_str(default);
            rest = inner.get(end + 1..).unwrap_or("");
        }
        out.push_str(rest);
        out.replace("$0", "")
    }

    #[test]
    fn the_snippets_are_clauses_the_parser_reads() {
        let bodies = CLAUSE_SNIPPETS.iter().map(|(_, _, body)| *body);
        let distributions = DISTRIBUTIONS.iter().map(|d| d.snippet);
        for body in bodies {
            let text = defaults(body);
            let (_, diagnostics) = coco_grammar::parse(coco_grammar::FileId::default(), &text);
            assert!(
                diagnostics.iter().all(|d| !d.is_error()),
                "{text}: {diagnostics:?}"
            );
        }
        for body in distributions {
            let text = format!("x ~ {}.", defaults(body));
            let (_, diagnostics) = coco_grammar::parse(coco_grammar::FileId::default(), &text);
            assert!(
                diagnostics.iter().all(|d| !d.is_error()),
                "{text}: {diagnostics:?}"
            );
        }
    }

    #[test]
    fn a_distribution_is_expected_after_a_tilde() -> Result<(), String> {
        let doc = document("v(z) ~ nor")?;
        assert!(after_tilde(&doc, doc.text.len()));
        assert!(after_tilde(&doc, 7));
        assert!(!after_tilde(&doc, 4));
        Ok(())
    }
}
