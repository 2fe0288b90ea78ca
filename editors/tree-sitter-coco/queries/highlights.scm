; Highlight queries for CoCo constitutions.
;
; No node is captured by two patterns with different names (checked by the tree-sitter binding's tests on
; the examples, the stdlib and a sample of every construct), so the editors that let the FIRST matching
; pattern win (Helix before 25.07) and those that let the LAST win (Neovim, Zed, the tree-sitter CLI,
; Helix 25.07) highlight alike (editors/README.md). Patterns are kept apart by position (an atom where a
; term stands, a functor where a goal is called, a clause head) and by name tests (`true`, `fail`,
; `false`, `_`, `not`, the builtins, the distributions, the directives written as facts). The one
; exception, the argument types and kinds of `:- builtin(...)` declarations, stands both before and
; after the atom patterns, so either rule picks it.

; `:- builtin(name(type, ...), kind).` in stdlib files (repeated at the end of the file: see the top).

(directive
  body: (compound
    argument: (compound
      argument: (atom) @type))
  (#any-of? @type "location" "tag" "number" "integer" "atom" "list" "term"))

(directive
  body: (compound
    argument: (atom) @type.qualifier .)
  (#any-of? @type.qualifier "probability" "normal" "deterministic"))

; Data: an atom wherever a term stands (not as a functor or a clause head).

([
  (clause body: (atom) @constant)
  (directive body: (atom) @constant)
  (_ probability: (atom) @constant)
  (_ distribution: (atom) @constant)
  (_ left: (atom) @constant)
  (_ right: (atom) @constant)
  (_ condition: (atom) @constant)
  (_ then: (atom) @constant)
  (_ goal: (atom) @constant)
  (_ argument: (atom) @constant)
  (_ element: (atom) @constant)
  (_ tail: (atom) @constant)
  (parenthesized (atom) @constant)
 ]
  (#not-any-of? @constant "true" "fail" "false"))
((variable) @variable
  (#not-eq? @variable "_"))

((variable) @variable.builtin
  (#eq? @variable.builtin "_"))

(quoted_atom) @string.special.symbol
(string) @string
(integer) @number
(float) @number.float

((atom) @constant.builtin
  (#any-of? @constant.builtin "true" "fail" "false"))

; Operators and punctuation.

[
  "<"
  ">"
  "=<"
  ">="
  "=:="
  "=\\="
  "="
  "\\="
  "=="
  "\\=="
  "+"
  "-"
  "*"
  "/"
  "//"
  "**"
  "^"
] @operator

; ProbLog's further operators, matched by text so that this file also compiles against a parser generated
; before they were added to grammar.js (regenerate src/ with the tree-sitter CLI to parse them).
((_ operator: _ @operator)
  (#any-of? @operator "/\\" "\\/" "\\" "<<" ">>" "@<" "@>" "@=<" "@>=" "=.."))

((_ operator: _ @keyword.operator)
  (#any-of? @keyword.operator "rem" "div" "xor" "<-"))

[
  "::"
  "~"
  ":-"
  "\\+"
  "is"
  "mod"
] @keyword.operator

[
  ","
  ";"
  "|"
  "."
] @punctuation.delimiter

; Parsed but not supported: the compiler rejects them.

[
  (cut)
  "->"
  "*->"
] @error

[
  "("
  ")"
  "["
  "]"
  "{"
  "}"
] @punctuation.bracket

; Calls: a functor where a goal or a term stands (not a clause head), other than `not` and the builtins.

([
  (clause body: (compound functor: (atom) @function.call))
  (_ probability: (compound functor: (atom) @function.call))
  (_ left: (compound functor: (atom) @function.call))
  (_ right: (compound functor: (atom) @function.call))
  (_ condition: (compound functor: (atom) @function.call))
  (_ then: (compound functor: (atom) @function.call))
  (_ goal: (compound functor: (atom) @function.call))
  (_ argument: (compound functor: (atom) @function.call))
  (_ element: (compound functor: (atom) @function.call))
  (_ tail: (compound functor: (atom) @function.call))
  (parenthesized (compound functor: (atom) @function.call))
 ]
  (#not-any-of? @function.call "not"
    "over" "distance" "depth"
    "between" "succ" "plus" "member" "memberchk" "append" "length" "nth0" "nth1" "reverse"
    "sum_list" "max_list" "min_list"
    "call" "once" "findall" "all" "all_or_none" "forall" "aggregate_all" "aggregate" "subquery"
    "==" "@<" "@>" "@=<" "@>=" "compare" "sort" "var" "nonvar" "atom" "atomic" "compound" "callable"
    "number" "integer" "float" "simple" "ground" "is_list" "=.." "functor" "arg"))

((directive
  body: (compound functor: (atom) @function.call))
  (#not-any-of? @function.call "builtin" "use_module" "consult" "csv_load" "unknown"))

; The predicate a clause defines (`query`, `evidence` and `doubt_feature` facts are directives: below).

((clause head: (compound functor: (atom) @function))
  (#not-any-of? @function "query" "evidence" "doubt_feature"))
(clause head: (atom) @function)
(probabilistic_head atom: (compound functor: (atom) @function))
(probabilistic_head atom: (atom) @function)
(distributional_head atom: (compound functor: (atom) @function))
(distributional_head atom: (atom) @function)

; `not(Goal)` is negation as failure.

((compound
  functor: (atom) @keyword.operator)
  (#eq? @keyword.operator "not"))

; The stdlib builtins the runtime implements, where they are called: stdlib/spatial.coco, then
; stdlib/prelude.coco (the list above names the same builtins).

([
  (clause body: (compound functor: (atom) @function.builtin))
  (directive body: (compound functor: (atom) @function.builtin))
  (_ probability: (compound functor: (atom) @function.builtin))
  (_ left: (compound functor: (atom) @function.builtin))
  (_ right: (compound functor: (atom) @function.builtin))
  (_ condition: (compound functor: (atom) @function.builtin))
  (_ then: (compound functor: (atom) @function.builtin))
  (_ goal: (compound functor: (atom) @function.builtin))
  (_ argument: (compound functor: (atom) @function.builtin))
  (_ element: (compound functor: (atom) @function.builtin))
  (_ tail: (compound functor: (atom) @function.builtin))
  (parenthesized (compound functor: (atom) @function.builtin))
 ]
  (#any-of? @function.builtin
    "over" "distance" "depth"
    "between" "succ" "plus" "member" "memberchk" "append" "length" "nth0" "nth1" "reverse"
    "sum_list" "max_list" "min_list"
    "call" "once" "findall" "all" "all_or_none" "forall" "aggregate_all" "aggregate" "subquery"
    "==" "@<" "@>" "@=<" "@>=" "compare" "sort" "var" "nonvar" "atom" "atomic" "compound" "callable"
    "number" "integer" "float" "simple" "ground" "is_list" "=.." "functor" "arg"))

; The distribution of a distributional clause; any other name is not a distribution.

((distributional_head
  distribution: (compound
    functor: (atom) @error))
  (#not-any-of? @error "normal" "uniform" "beta" "exponential"))

((distributional_head
  distribution: (compound
    functor: (atom) @function.builtin))
  (#any-of? @function.builtin "normal" "uniform" "beta" "exponential"))

; The keyword of `:- builtin(name(type, ...), kind).` and of ProbLog's directives (`:- use_module(library(lists)).`,
; `:- consult(File).`, `:- csv_load(File, Predicate).`, `:- unknown(fail).`), then the types and kinds of
; `builtin` declarations again (see the top).

((directive
  body: (compound
    functor: (atom) @keyword.directive))
  (#any-of? @keyword.directive "builtin" "use_module" "consult" "csv_load" "unknown"))

(directive
  body: (compound
    argument: (compound
      argument: (atom) @type))
  (#any-of? @type "location" "tag" "number" "integer" "atom" "list" "term"))

(directive
  body: (compound
    argument: (atom) @type.qualifier .)
  (#any-of? @type.qualifier "probability" "normal" "deterministic"))

; Directives written as facts: query/1, evidence/1,2, doubt_feature/2.

(clause
  head: (compound
    functor: (atom) @keyword.directive)
  (#any-of? @keyword.directive "query" "evidence" "doubt_feature"))

; Comments.

(line_comment) @comment
(block_comment) @comment
(doc_comment) @comment.documentation
