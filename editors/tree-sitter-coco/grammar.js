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
  // ProbLog's `:` (priority 600, xfy): `s1:a`, `s1:p(X) = Y`, between comparison and `+`.
  scope: 6,
  additive: 7,
  multiplicative: 8,
  // Unary minus is looser than power, as in Prolog: `-X ** 2` is `-(X ** 2)`.
  unary: 9,
  power: 10,
};

// The operators that stand alone as an atom, in parentheses anywhere (`O = (<)`) or bare as a whole
// argument or list element (`f(+, -)`, `[(+), 1]`): the real parser's `OpAtom` and `OpWord`, and `:`.
// `,` and `|` are not atoms, as in ProbLog.
const OPERATOR_ATOMS = [
  '=', '\\=', '==', '\\==', '<', '>', '=<', '>=', '=:=', '=\\=', '::', '~', '=..', '@<', '@>', '@=<', '@>=',
  ':-', '<-', ';', '->', '*->', '\\+', 'not', '+', '-', '*', '/', '//', '**', '^', '\\', '/\\', '\\/', '<<', '>>',
  'is', 'mod', 'rem', 'div', 'xor', ':',
];

const commaSep1 = (rule) => seq(rule, repeat(seq(',', rule)));

module.exports = grammar({
  name: 'coco',

  extras: $ => [/\s/, $.line_comment, $.doc_comment, $.block_comment],

  word: $ => $.atom,

  // `sum<V>` and the comparison `sum < V`: decided by what follows the `>` (`,` or `)` for the aggregate).
  conflicts: $ => [[$.aggregate, $._term]],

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
      $.scoped,
    ),

    // `(Body)`, or an operator as an atom in parentheses: `O = (<)`.
    parenthesized: $ => seq('(', choice($._body, $.operator_atom), ')'),

    // An operator as an atom: `(<)`, `(\+)`, `f(+, -)`.
    operator_atom: _ => choice(...OPERATOR_ATOMS),

    // A whole list element: any term or a bare operator atom (`[+, -]`). The precedence reads `not(a, b)`
    // as the compound rather than `not` applied to the parenthesized `(a, b)`: where a term could be
    // either an argument or a parenthesized body, it is an argument.
    _element: $ => prec(1, choice($._term, $.operator_atom)),

    // A whole argument: a list element or (as the last argument of a clause head, which the compiler
    // checks) ProbLog's aggregate `sum<V>`.
    _argument: $ => choice($._element, $.aggregate),

    // ProbLog's aggregate `sum<V>` (library(aggregate)): `dept_total(D, sum<S>) :- salary(D, S).`
    aggregate: $ => seq(field('function', $.atom), '<', field('variable', $.variable), '>'),

    // ProbLog's scope `s1:a` (the `:` operator, priority 600, right-associative): `query(s1:a)`.
    scoped: $ => prec.right(PREC.scope, seq(field('scope', $._term), ':', field('goal', $._term))),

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
      // `not(Goal)` is a compound, as ProbLog reads it (the keyword `not` as its functor atom), not `not`
      // applied to a parenthesized goal.
      field('functor', choice($.atom, $.quoted_atom, prec(1, alias('not', $.atom)))),
      '(',
      commaSep1(field('argument', $._argument)),
      ')',
    ),

    list: $ => seq(
      '[',
      optional(seq(
        commaSep1(field('element', $._element)),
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
