; Highlight queries for CoCo constitutions.
;
; When several patterns capture the same node, the LAST one wins (Neovim, Zed, the tree-sitter CLI and
; Helix since 24.03 agree on this; editors/README.md), so the general patterns (atoms, calls) come first
; and the specific ones (clause heads, builtins, directives) after them. Where a name test can keep two
; patterns apart, it does (`true`, `fail`, `false` are never also plain constants, `_` never also a plain
; variable), so those nodes come out the same under the older first-wins rule.

; Data.

((atom) @constant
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

; Calls.

(compound functor: (_) @function.call)

; The predicate a clause defines.

(clause head: (compound functor: (_) @function))
(clause head: (atom) @function)
(probabilistic_head atom: (compound functor: (_) @function))
(probabilistic_head atom: (atom) @function)
(distributional_head atom: (compound functor: (_) @function))
(distributional_head atom: (atom) @function)

; `not(Goal)` is negation as failure.

((compound
  functor: (atom) @keyword.operator)
  (#eq? @keyword.operator "not"))

; The stdlib builtins the runtime implements: stdlib/spatial.coco, then stdlib/prelude.coco.

((compound
  functor: (atom) @function.builtin)
  (#any-of? @function.builtin
    "over" "distance" "depth"
    "between" "succ" "plus" "member" "memberchk" "append" "length" "nth0" "nth1" "reverse"
    "sum_list" "max_list" "min_list"
    "call" "once" "findall" "all" "all_or_none" "forall" "aggregate_all"
    "==" "@<" "@>" "@=<" "@>=" "compare" "sort" "var" "nonvar" "atom" "atomic" "compound" "callable"
    "number" "integer" "float" "simple" "ground" "is_list" "=.." "functor" "arg"))

; The distribution of a distributional clause; any other name is not a distribution.

(distributional_head
  distribution: (compound
    functor: (atom) @error))

(distributional_head
  distribution: (compound
    functor: (atom) @function.builtin)
  (#any-of? @function.builtin "normal" "uniform" "beta" "exponential"))

; `:- builtin(name(type, ...), kind).` in stdlib files. tree-sitter-highlight drops a whole match when a
; later match claims one of its nodes, so no two of these patterns capture the same node: the argument types
; and the kind are recognised by their names, and the keyword and the builtin's name share one pattern.

(directive
  body: (compound
    argument: (compound
      argument: (atom) @type))
  (#any-of? @type "location" "tag" "number" "integer" "atom" "list" "term"))

(directive
  body: (compound
    argument: (atom) @type.qualifier .)
  (#any-of? @type.qualifier "probability" "normal" "deterministic"))

(directive
  body: (compound
    functor: (atom) @keyword.directive)
  (#eq? @keyword.directive "builtin"))

(directive
  body: (compound
    functor: (atom) @keyword.directive
    .
    argument: (compound
      functor: (atom) @function.builtin))
  (#eq? @keyword.directive "builtin"))

; Directives written as facts: query/1, evidence/1,2, doubt_feature/2.

(clause
  head: (compound
    functor: (atom) @keyword.directive)
  (#any-of? @keyword.directive "query" "evidence" "doubt_feature"))

; Comments.

(line_comment) @comment
(block_comment) @comment
(doc_comment) @comment.documentation
