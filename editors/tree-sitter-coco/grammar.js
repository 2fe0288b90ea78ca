/**
 * @file Tree-sitter grammar for CoCo constitutions (.coco): ProbLog syntax plus distributional clauses
 *       (`head ~ normal(Mu, Sigma)`) and `doubt_feature` declarations.
 *
 * The grammar mirrors the operator table of docs/language.md (Prolog's standard priorities). A clause is a
 * head with an optional body; a head is an atom or compound, `P :: head`, an annotated disjunction
 * `P1 :: h1 ; P2 :: h2`, or a distributional head `head ~ dist(...)`. Bodies are goals joined by `,` and
 * `;`, with `\+` negation, comparisons, `is` and unification. `query`, `evidence`, `doubt_feature` and
 * `:- builtin(...)` are ordinary clauses and directives here; the highlight queries pick them out by name.
 */

/* eslint-disable arrow-parens, camelcase */

// Binding strength, loosest first. Prolog priority 1100 (`;`) is the loosest in a body.
const PREC = {
  disjunction: 1,
  if_then: 2,
  conjunction: 3,
  negation: 4,
  comparison: 5,
  additive: 6,
  multiplicative: 7,
  // Unary minus is looser than power, as in Prolog: `-X ** 2` is `-(X ** 2)`.
  unary: 8,
  power: 9,
};

const commaSep1 = (rule) => seq(rule, repeat(seq(',', rule)));

module.exports = grammar({
  name: 'coco',

  extras: $ => [/\s/, $.line_comment, $.doc_comment, $.block_comment],

  word: $ => $.atom,

  rules: {
    source_file: $ => repeat(choice($.clause, $.directive)),

    // `%!` must win over `%` for the same text, hence the higher lexical precedence.
    doc_comment: _ => token(prec(2, seq('%!', /[^\n]*/))),
    line_comment: _ => token(prec(1, seq('%', /[^\n]*/))),
    block_comment: _ => token(seq('/*', /[^*]*\*+([^/*][^*]*\*+)*/, '/')),

    // `head.` or `head :- body.`
    clause: $ => seq(
      field('head', $._head),
      optional(seq(choice(':-', '<-'), field('body', $._body))),
      $._end,
    ),

    // `:- goal.`, including the stdlib's `:- builtin(signature, kind).`
    directive: $ => seq(':-', field('body', $._body), $._end),

    _end: _ => '.',

    _head: $ => choice(
      $._term,
      $.probabilistic_head,
      $.annotated_disjunction,
      $.distributional_head,
    ),

    // `0.3 :: a(X)`
    probabilistic_head: $ => seq(
      field('probability', $._term),
      '::',
      field('atom', $._term),
    ),

    // `0.3 :: a ; 0.5 :: b`
    annotated_disjunction: $ => seq(
      $.probabilistic_head,
      repeat1(seq(';', $.probabilistic_head)),
    ),

    // `velocity(z) ~ normal(0.3, 0.1)`
    distributional_head: $ => seq(
      field('atom', $._term),
      '~',
      field('distribution', $._term),
    ),

    _body: $ => choice($._term, $.conjunction, $.disjunction, $.if_then),

    conjunction: $ => prec.right(PREC.conjunction, seq(
      field('left', $._body), ',', field('right', $._body),
    )),

    disjunction: $ => prec.right(PREC.disjunction, seq(
      field('left', $._body), ';', field('right', $._body),
    )),

    // `C -> T` and `C *-> T` are parsed so that editors show them; the compiler rejects them (E0103).
    if_then: $ => prec.right(PREC.if_then, seq(
      field('condition', $._body), field('operator', choice('->', '*->')), field('then', $._body),
    )),

    // Everything that can stand as an argument (Prolog priority 999 and below).
    _term: $ => choice(
      $.variable,
      $.atom,
      $.quoted_atom,
      $.integer,
      $.float,
      $.string,
      $.compound,
      $.list,
      $.set,
      $.parenthesized,
      $.cut,
      $.negation,
      $.comparison,
      $.binary_expression,
      $.unary_expression,
    ),

    parenthesized: $ => seq('(', $._body, ')'),

    // The cut is parsed so that editors show it; the compiler rejects it (E0103).
    cut: _ => '!',

    negation: $ => prec.right(PREC.negation, seq(choice('\\+', 'not'), field('goal', $._term))),

    comparison: $ => prec.left(PREC.comparison, seq(
      field('left', $._term),
      field('operator', choice('<', '>', '=<', '>=', '=:=', '=\\=', '=', '\\=', '==', '\\==', 'is', '@<', '@>', '@=<', '@>=', '=..')),
      field('right', $._term),
    )),

    binary_expression: $ => choice(
      prec.left(PREC.additive, seq(
        field('left', $._term), field('operator', choice('+', '-', 'xor', '/\\', '\\/')), field('right', $._term),
      )),
      prec.left(PREC.multiplicative, seq(
        field('left', $._term), field('operator', choice('*', '/', '//', 'mod', 'rem', 'div', '<<', '>>')), field('right', $._term),
      )),
      prec.right(PREC.power, seq(
        field('left', $._term), field('operator', choice('**', '^')), field('right', $._term),
      )),
    ),

    unary_expression: $ => prec(PREC.unary, seq(field('operator', choice('-', '\\')), field('argument', $._term))),

    // `f(a, B)`. Like the real parser (and unlike standard Prolog) it accepts a space before the `(`; no
    // other reading of an atom followed by `(` exists, so this is not ambiguous.
    compound: $ => seq(
      field('functor', choice($.atom, $.quoted_atom)),
      '(',
      commaSep1(field('argument', $._term)),
      ')',
    ),

    list: $ => seq(
      '[',
      optional(seq(
        commaSep1(field('element', $._term)),
        optional(seq('|', field('tail', $._term))),
      )),
      ']',
    ),

    set: $ => seq('{', optional(commaSep1(field('element', $._term))), '}'),

    variable: _ => /[A-Z_][A-Za-z0-9_]*/,
    atom: _ => /[a-z][A-Za-z0-9_]*/,
    quoted_atom: _ => token(seq("'", repeat(choice(/[^'\\\n]/, /\\./, "''")), "'")),
    string: _ => token(seq('"', repeat(choice(/[^"\\\n]/, /\\./, '""')), '"')),
    integer: _ => /[0-9]+/,
    float: _ => token(choice(
      /[0-9]+\.[0-9]+([eE][+-]?[0-9]+)?/,
      /[0-9]+[eE][+-]?[0-9]+/,
    )),
  },
});
