//! The lexer: logos turns source text into tokens with byte spans.
//!
//! Comments and whitespace are skipped; `%!` doc comments are kept as their own token so that the parser
//! driver can attach them to the next item. A character that starts no token, an unterminated block
//! comment or quote, and a number that does not fit become `Tok::Error` with a code, so the driver can report
//! them and keep lexing: lexing never stops early and never panics.

use crate::codes::Code;
use logos::Logos;

#[derive(Clone, Debug, PartialEq, Default)]
pub enum LexError {
    #[default]
    UnexpectedCharacter,
    UnterminatedComment,
    UnterminatedString,
    InvalidNumber,
    /// An escape sequence the language does not define (`\q`), or a code that is no character; the text of
    /// the escape.
    UnknownEscape(String),
}

impl LexError {
    pub fn code(&self) -> Code {
        match self {
            LexError::UnexpectedCharacter => Code::UnexpectedCharacter,
            LexError::UnterminatedComment => Code::UnterminatedComment,
            LexError::UnterminatedString => Code::UnterminatedString,
            LexError::InvalidNumber => Code::InvalidNumber,
            LexError::UnknownEscape(_) => Code::UnknownEscape,
        }
    }
}

#[derive(Logos, Clone, Debug, PartialEq)]
#[logos(error = LexError)]
#[logos(skip r"[ \t\r\n\f\u{FEFF}]+")]
pub enum Tok {
    // A comment runs to the end of its line: the greedy repetition stops at the newline, which is intended.
    #[regex(r"%![^\n\r]*", |lex| lex.slice()[2..].trim().to_string(), priority = 10, allow_greedy = true)]
    DocComment(String),
    #[regex(r"%[^\n\r]*", logos::skip, priority = 5, allow_greedy = true)]
    #[token("/*", block_comment)]
    Comment,

    #[regex(r"[A-Z_][A-Za-z0-9_]*", |lex| lex.slice().to_string())]
    Var(String),
    #[regex(r"[a-z][A-Za-z0-9_]*", |lex| lex.slice().to_string())]
    Name(String),
    #[token("'", quoted_atom)]
    QuotedName(String),
    #[token("\"", string_literal)]
    Str(String),
    #[regex(r"[0-9]+", |lex| lex.slice().parse::<i64>().map_err(|_| LexError::InvalidNumber))]
    #[regex(r"0x[0-9a-fA-F]+", |lex| radix_int(lex.slice(), 16))]
    #[regex(r"0o[0-7]+", |lex| radix_int(lex.slice(), 8))]
    #[regex(r"0b[01]+", |lex| radix_int(lex.slice(), 2))]
    #[regex(r"0'([^\\'\n]|\\.|'')", |lex| char_code(lex.slice()))]
    Int(i64),
    #[regex(r"[0-9]+\.[0-9]+([eE][+-]?[0-9]+)?", parse_float)]
    #[regex(r"[0-9]+[eE][+-]?[0-9]+", parse_float)]
    Float(f64),

    #[token("(")]
    LParen,
    #[token(")")]
    RParen,
    #[token("[")]
    LBracket,
    #[token("]")]
    RBracket,
    #[token("{")]
    LBrace,
    #[token("}")]
    RBrace,
    #[token(",")]
    Comma,
    #[token("|")]
    Bar,
    #[token(".")]
    Dot,
    #[token(":-")]
    Neck,
    #[token("::")]
    ProbSep,
    /// ProbLog's scope operator (`Scope:Goal`, xfy 600): `s1:a` is the term `':'(s1, a)`.
    #[token(":")]
    Colon,
    #[token(";")]
    Semicolon,
    #[token("->")]
    Arrow,
    #[token("*->")]
    SoftArrow,
    #[token("!")]
    Cut,
    #[token("~")]
    Tilde,
    #[token("\\+")]
    NotProvable,
    #[token("=")]
    Unify,
    #[token("\\=")]
    NotUnify,
    #[token("==")]
    Identical,
    #[token("\\==")]
    NotIdentical,
    #[token("<")]
    Lt,
    #[token(">")]
    Gt,
    #[token("=<")]
    Le,
    #[token(">=")]
    Ge,
    #[token("=:=")]
    ArithEq,
    #[token("=\\=")]
    ArithNe,
    #[token("is")]
    Is,
    #[token("+")]
    Plus,
    #[token("-")]
    Minus,
    #[token("*")]
    Star,
    #[token("/")]
    Slash,
    #[token("//")]
    DoubleSlash,
    #[token("mod")]
    Mod,
    #[token("**")]
    Power,
    #[token("^")]
    Caret,
    #[token("<-")]
    BackNeck,
    #[token("not")]
    Not,
    #[token("=..")]
    Univ,
    #[token("@<")]
    TermLt,
    #[token("@>")]
    TermGt,
    #[token("@=<")]
    TermLe,
    #[token("@>=")]
    TermGe,
    #[token("rem")]
    Rem,
    #[token("div")]
    Div,
    #[token("xor")]
    Xor,
    #[token("/\\")]
    BitAnd,
    #[token("\\/")]
    BitOr,
    #[token("\\")]
    BitNot,
    #[token("<<")]
    ShiftLeft,
    #[token(">>")]
    ShiftRight,
    /// ProbLog's aggregate `<V>` in `sum<V>`: never lexed, the parser driver makes it from the tokens
    /// `<`, a variable and `>` after a name and before `,` or `)` (`parser.rs`, `aggregate_tokens`).
    AggregateVar(String),
}

/// `0x1F`, `0o17`, `0b101`: an integer in another base.
fn radix_int(slice: &str, radix: u32) -> Result<i64, LexError> {
    i64::from_str_radix(slice.get(2..).unwrap_or(""), radix).map_err(|_| LexError::InvalidNumber)
}

/// `0'a`: the character code of `a` (`0'\n` a newline, `0''` or `0'\'` the quote).
fn char_code(slice: &str) -> Result<i64, LexError> {
    let body = slice.get(2..).unwrap_or("");
    let ch = match body {
        "''" => '\'',
        _ if body.starts_with('\\') => match body.chars().nth(1) {
            Some('n') => '\n',
            Some('t') => '\t',
            Some('r') => '\r',
            Some('0') => '\0',
            Some('s') => ' ',
            Some(other) => other,
            None => return Err(LexError::InvalidNumber),
        },
        _ => body.chars().next().ok_or(LexError::InvalidNumber)?,
    };
    Ok(i64::from(u32::from(ch)))
}

/// Keywords and operator symbols of the lexer, for the test that the editor grammars agree with it.
pub const KEYWORDS: &[&str] = &[
    "is",
    "mod",
    "rem",
    "div",
    "xor",
    "not",
    "query",
    "evidence",
    "doubt_feature",
    "builtin",
];

/// Every fixed symbol the lexer knows, for the editor-agreement and token-soup tests.
pub const SYMBOLS: &[&str] = &[
    "(", ")", "[", "]", "{", "}", ",", "|", ".", ":-", "::", ";", "->", "*->", "!", "~", "\\+",
    "=", "\\=", "==", "\\==", "<", ">", "=<", ">=", "=:=", "=\\=", "+", "-", "*", "/", "//", "**",
    "^", "<-", "=..", "@<", "@>", "@=<", "@>=", "/\\", "\\/", "\\", "<<", ">>",
];

fn parse_float(lex: &mut logos::Lexer<Tok>) -> Result<f64, LexError> {
    match lex.slice().parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        _ => Err(LexError::InvalidNumber),
    }
}

fn block_comment(lex: &mut logos::Lexer<Tok>) -> logos::FilterResult<(), LexError> {
    match lex.remainder().find("*/") {
        Some(end) => {
            lex.bump(end + 2);
            logos::FilterResult::Skip
        }
        None => {
            lex.bump(lex.remainder().len());
            logos::FilterResult::Error(LexError::UnterminatedComment)
        }
    }
}

/// Reads up to the closing quote: a doubled quote stands for itself, a backslash starts an escape
/// ([`read_escape`]). A bad escape is reported after the closing quote is found, so that lexing resumes
/// after the whole quoted text.
fn read_quoted(lex: &mut logos::Lexer<Tok>, quote: char) -> Result<String, LexError> {
    let mut text = String::new();
    let mut bad_escape: Option<LexError> = None;
    let mut chars = lex.remainder().char_indices().peekable();
    while let Some((offset, ch)) = chars.next() {
        if ch == quote {
            if let Some(&(_, next)) = chars.peek() {
                if next == quote {
                    chars.next();
                    text.push(quote);
                    continue;
                }
            }
            lex.bump(offset + ch.len_utf8());
            return match bad_escape {
                Some(error) => Err(error),
                None => Ok(text),
            };
        }
        if ch == '\n' {
            break;
        }
        if ch == '\\' {
            if chars.peek().is_none() {
                break;
            }
            match read_escape(&mut chars) {
                Ok(Some(escaped)) => text.push(escaped),
                Ok(None) => {}
                Err(error) => {
                    bad_escape.get_or_insert(error);
                }
            }
            continue;
        }
        text.push(ch);
    }
    // Unterminated: consume to the end of the line, so that lexing resumes on the next one.
    let line_len = lex.remainder().find('\n').unwrap_or(lex.remainder().len());
    lex.bump(line_len);
    Err(LexError::UnterminatedString)
}

/// Reads one escape sequence after a backslash, as SWI-Prolog does: `\n \t \r \a \b \f \v \e \s \0`, an
/// octal `\101\`, a hexadecimal `\x41\` (the closing backslash optional), `\u00e9` and `\U0001F600`, a
/// backslash, quote or backquote for itself, and a backslash before a newline for nothing (the text goes
/// on on the next line). `Ok(None)` is that continuation; an escape the language does not define, or a
/// code that is no character, is an error with the escape's text (SWI: "undefined escape sequence").
fn read_escape(
    chars: &mut std::iter::Peekable<std::str::CharIndices<'_>>,
) -> Result<Option<char>, LexError> {
    let Some((_, escaped)) = chars.next() else {
        return Err(LexError::UnterminatedString);
    };
    let simple = match escaped {
        'n' => Some('\n'),
        't' => Some('\t'),
        'r' => Some('\r'),
        'a' => Some('\u{7}'),
        'b' => Some('\u{8}'),
        'f' => Some('\u{c}'),
        'v' => Some('\u{b}'),
        'e' => Some('\u{1b}'),
        's' => Some(' '),
        '\\' | '\'' | '"' | '`' => Some(escaped),
        _ => None,
    };
    if let Some(ch) = simple {
        return Ok(Some(ch));
    }
    let (radix, max_digits, closing, mut text) = match escaped {
        '\n' => return Ok(None),
        'x' => (16, 8, true, String::from("\\x")),
        'u' => (16, 4, false, String::from("\\u")),
        'U' => (16, 8, false, String::from("\\U")),
        '0'..='7' => (8, 11, true, format!("\\{escaped}")),
        other => return Err(LexError::UnknownEscape(format!("\\{other}"))),
    };
    let mut digits = String::new();
    if radix == 8 {
        digits.push(escaped);
    }
    while digits.len() < max_digits {
        match chars.peek() {
            Some(&(_, digit)) if digit.is_digit(radix) => {
                digits.push(digit);
                text.push(digit);
                chars.next();
            }
            _ => break,
        }
    }
    // `\x41\` and `\101\` end with a backslash (ISO); SWI also reads them without it.
    if closing && matches!(chars.peek(), Some(&(_, '\\'))) {
        chars.next();
        text.push('\\');
    }
    let exact_length = matches!(escaped, 'u' | 'U') && digits.len() != max_digits;
    let code = u32::from_str_radix(&digits, radix).ok();
    match code.and_then(char::from_u32) {
        Some(ch) if !digits.is_empty() && !exact_length => Ok(Some(ch)),
        _ => Err(LexError::UnknownEscape(text)),
    }
}

fn quoted_atom(lex: &mut logos::Lexer<Tok>) -> Result<String, LexError> {
    read_quoted(lex, '\'')
}

fn string_literal(lex: &mut logos::Lexer<Tok>) -> Result<String, LexError> {
    read_quoted(lex, '"')
}

impl std::fmt::Display for Tok {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Tok::DocComment(_) => write!(f, "doc comment"),
            Tok::Comment => write!(f, "comment"),
            Tok::Var(name) => write!(f, "variable `{name}`"),
            Tok::Name(name) => write!(f, "atom `{name}`"),
            Tok::QuotedName(name) => write!(f, "atom `'{name}'`"),
            Tok::Str(_) => write!(f, "string"),
            Tok::Int(value) => write!(f, "number `{value}`"),
            Tok::Float(value) => write!(f, "number `{value}`"),
            Tok::AggregateVar(name) => write!(f, "aggregate `<{name}>`"),
            other => write!(f, "`{}`", symbol_text(other)),
        }
    }
}

fn symbol_text(tok: &Tok) -> &'static str {
    match tok {
        Tok::LParen => "(",
        Tok::RParen => ")",
        Tok::LBracket => "[",
        Tok::RBracket => "]",
        Tok::LBrace => "{",
        Tok::RBrace => "}",
        Tok::Comma => ",",
        Tok::Bar => "|",
        Tok::Dot => ".",
        Tok::Neck => ":-",
        Tok::ProbSep => "::",
        Tok::Colon => ":",
        Tok::Semicolon => ";",
        Tok::Arrow => "->",
        Tok::SoftArrow => "*->",
        Tok::Cut => "!",
        Tok::Tilde => "~",
        Tok::NotProvable => "\\+",
        Tok::Unify => "=",
        Tok::NotUnify => "\\=",
        Tok::Identical => "==",
        Tok::NotIdentical => "\\==",
        Tok::Lt => "<",
        Tok::Gt => ">",
        Tok::Le => "=<",
        Tok::Ge => ">=",
        Tok::ArithEq => "=:=",
        Tok::ArithNe => "=\\=",
        Tok::Is => "is",
        Tok::Plus => "+",
        Tok::Minus => "-",
        Tok::Star => "*",
        Tok::Slash => "/",
        Tok::DoubleSlash => "//",
        Tok::Mod => "mod",
        Tok::Power => "**",
        Tok::Caret => "^",
        Tok::BackNeck => "<-",
        Tok::Not => "not",
        Tok::Univ => "=..",
        Tok::TermLt => "@<",
        Tok::TermGt => "@>",
        Tok::TermLe => "@=<",
        Tok::TermGe => "@>=",
        Tok::Rem => "rem",
        Tok::Div => "div",
        Tok::Xor => "xor",
        Tok::BitAnd => "/\\",
        Tok::BitOr => "\\/",
        Tok::BitNot => "\\",
        Tok::ShiftLeft => "<<",
        Tok::ShiftRight => ">>",
        _ => "?",
    }
}

/// The text of an operator token that can stand alone as an atom (`X == +`, `(<)`, `f(+, -)`): the
/// grammar's `OpAtom` set. The operator words (`is`, `mod`, ...) are names already; brackets, `,`,
/// `|`, `.` and `!` are no operators.
pub(crate) fn operator_atom(tok: &Tok) -> Option<&'static str> {
    let not_operator = matches!(
        tok,
        Tok::LParen
            | Tok::RParen
            | Tok::LBracket
            | Tok::RBracket
            | Tok::LBrace
            | Tok::RBrace
            | Tok::Comma
            | Tok::Bar
            | Tok::Dot
            | Tok::Cut
            | Tok::Is
            | Tok::Mod
            | Tok::Rem
            | Tok::Div
            | Tok::Xor
    );
    let text = symbol_text(tok);
    (!not_operator && text != "?").then_some(text)
}

/// Whether a token is an infix operator that is no prefix operator too (`=`, `*`, `:`, `;` ... but not
/// `-`, `+`, `\`, `\+`): no term can start with it.
pub(crate) fn infix_only(tok: &Tok) -> bool {
    !matches!(
        tok,
        Tok::Plus | Tok::Minus | Tok::BitNot | Tok::NotProvable | Tok::Not
    ) && (operator_atom(tok).is_some()
        || matches!(tok, Tok::Is | Tok::Mod | Tok::Rem | Tok::Div | Tok::Xor))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lex_one(text: &str) -> Option<Result<Tok, LexError>> {
        Tok::lexer(text).next()
    }

    #[test]
    fn escapes_are_read_as_swi_prolog_reads_them() {
        let atom = |text: &str| match lex_one(text) {
            Some(Ok(Tok::QuotedName(name))) => Ok(name),
            other => Err(format!("{other:?}")),
        };
        assert_eq!(atom(r"'a\nb\tc'"), Ok("a\nb\tc".to_string()));
        assert_eq!(atom(r"'\x41\'"), Ok("A".to_string()));
        assert_eq!(atom(r"'\x41'"), Ok("A".to_string()));
        assert_eq!(atom(r"'\101\'"), Ok("A".to_string()));
        assert_eq!(atom(r"'\u00e9'"), Ok("\u{e9}".to_string()));
        assert_eq!(atom(r"'\U0001F600'"), Ok("\u{1F600}".to_string()));
        assert_eq!(atom(r"'it\'s \\ \s\e'"), Ok("it's \\  \u{1b}".to_string()));
        assert_eq!(atom("'one \\\ntwo'"), Ok("one two".to_string()));
        assert_eq!(atom("'don''t'"), Ok("don't".to_string()));
        for bad in [r"'\q'", r"'\x'", r"'\u00e'", r"'\xD800\'", r"'\U00110000'"] {
            assert!(
                matches!(lex_one(bad), Some(Err(LexError::UnknownEscape(_)))),
                "{bad}: {:?}",
                lex_one(bad)
            );
        }
        // The bad escape names itself, and lexing resumes after the closing quote.
        let mut lexer = Tok::lexer(r"'a\qb' c");
        assert_eq!(
            lexer.next(),
            Some(Err(LexError::UnknownEscape(r"\q".to_string())))
        );
        assert_eq!(lexer.next(), Some(Ok(Tok::Name("c".to_string()))));
        assert_eq!(
            lex_one("\"\\q\""),
            Some(Err(LexError::UnknownEscape(r"\q".to_string())))
        );
    }
}
