" Vim syntax file
" Language:    CoCo constitutions (.coco): ProbLog with distributional clauses and doubt features
" Maintainer:  the CoCo project
" Reference:   docs/language.md
"
" Install: copy (or symlink) syntax/ and ftdetect/ into ~/.vim (Vim) or ~/.config/nvim (Neovim), or add
" this folder to 'runtimepath'.

if exists('b:current_syntax')
  finish
endif

let s:cpo_save = &cpo
set cpo&vim

syn case match
" Atoms and variables are made of letters, digits and underscores.
setlocal iskeyword=a-z,A-Z,48-57,_

" Vim gives a position to the item defined LAST among those that match there (keywords always win), so
" the general items come first and the specific ones (heads, builtins, strings, comments) after them.

" Operators and punctuation. Within one pattern the first alternative that matches is taken, so the longer
" symbols are listed first.
syn match   cocoOperator  "\*\*\|//\|<<\|>>\|/\\\|\\/\|[-+*/^\\]"
syn match   cocoNeck      "<-"
syn match   cocoOperator  "=:=\|=\\=\|=<\|>=\|==\|\\==\|\\=\|[<>=]"
syn keyword cocoOperator  is mod rem div xor
syn match   cocoNeck      ":-"
syn match   cocoProbability "::"
syn match   cocoTilde     "\~"
syn match   cocoNegation  "\\+"
syn match   cocoUnsupported "!\|\*\=->"
syn match   cocoDelimiter "[,;|]"
syn match   cocoEnd       "\.\(\s\|%\|$\)\@="

" Numbers.
syn match   cocoNumber  "\<\d\+\>"
syn match   cocoFloat   "\<\d\+\.\d\+\([eE][-+]\=\d\+\)\=\>"
syn match   cocoFloat   "\<\d\+[eE][-+]\=\d\+\>"

" Variables; `_` alone is the anonymous variable.
syn match   cocoVariable  "\<[A-Z_][A-Za-z0-9_]*\>"
syn match   cocoAnonymous "\<_\>"

" Atoms, and functors (an atom followed by `(`; the parser allows a space between them).
syn match   cocoAtom      "\<[a-z][A-Za-z0-9_]*\>"
syn match   cocoFunctor   "\<[a-z][A-Za-z0-9_]*\ze\s*("
" The predicate a clause defines: the atom that starts a line, or follows a probability annotation.
syn match   cocoHead      "^[a-z][A-Za-z0-9_]*\ze\((\|\s*\(:-\|\.\(\s\|%\|$\)\|\~\)\)"
syn match   cocoHead      "\%(::\s*\)\@<=[a-z][A-Za-z0-9_]*\ze\((\|\s*\(:-\|[.;]\)\)"

" Language constants, negation, the stdlib builtins and the distributions.
syn keyword cocoConstant  true fail false
syn match   cocoNegation  "\<not\>"
" The stdlib builtins: stdlib/spatial.coco, then stdlib/prelude.coco.
syn match   cocoBuiltin   "\<\(over\|distance\|depth\)\ze\s*("
syn match   cocoBuiltin   "\<\(between\|succ\|plus\|member\|memberchk\|append\|length\|nth0\|nth1\|reverse\|sum_list\|max_list\|min_list\)\ze\s*("
syn match   cocoBuiltin   "\<\(call\|once\|findall\|all\|all_or_none\|forall\|aggregate_all\|aggregate\|subquery\|compare\|sort\|var\|nonvar\|atom\|atomic\|compound\|callable\|number\|integer\|float\|simple\|ground\|is_list\|functor\|arg\)\ze\s*("
" The term-order and univ builtins are operators: @< @> @=< @>= =.. (== is above).
syn match   cocoBuiltin   "@=<\|@>=\|@<\|@>\|=\.\."
syn match   cocoBadDistribution "\%(\~\s*\)\@<=[a-z][A-Za-z0-9_]*\ze("
syn match   cocoDistribution "\%(\~\s*\)\@<=\(normal\|uniform\|beta\|exponential\)\ze("

" Directives: query/1, evidence/1,2, doubt_feature/2, the stdlib's `:- builtin(...)` declarations, and
" ProbLog's use_module/1, consult/1, csv_load/2 and unknown/1.
syn match   cocoDirective "\<\(query\|evidence\|doubt_feature\|use_module\|consult\|csv_load\|unknown\)\ze\s*("
syn region  cocoBuiltinDecl matchgroup=cocoDirective start="\%(:-\s*\)\@<=builtin\ze(" end="\ze)\s*\.\|\ze\.\(\s\|%\|$\)" contains=TOP,cocoHead
syn match   cocoBuiltinDeclName contained containedin=cocoBuiltinDecl "\%(builtin(\s*\)\@<=[a-z][A-Za-z0-9_]*\ze("
syn keyword cocoBuiltinType contained containedin=cocoBuiltinDecl location tag number integer atom list term
syn keyword cocoBuiltinKind contained containedin=cocoBuiltinDecl probability normal deterministic

" Strings and quoted atoms.
syn match   cocoEscape  contained "\\.\|''\|\"\""
syn region  cocoString      start=+"+ skip=+\\.\|""+ end=+"+ oneline contains=cocoEscape
syn region  cocoQuotedAtom  start=+'+ skip=+\\.\|''+ end=+'+ oneline contains=cocoEscape

" Comments, last so that they win over everything they contain. `%!` doc comments are their own group.
syn keyword cocoTodo contained TODO FIXME XXX NOTE
syn match   cocoLineComment  "%.*$" contains=cocoTodo,@Spell
syn match   cocoDocComment   "%!.*$" contains=cocoTodo,@Spell
syn region  cocoBlockComment start="/\*" end="\*/" contains=cocoTodo,@Spell

hi def link cocoTodo            Todo
hi def link cocoLineComment     Comment
hi def link cocoBlockComment    Comment
hi def link cocoDocComment      SpecialComment
hi def link cocoNumber          Number
hi def link cocoFloat           Float
hi def link cocoString          String
hi def link cocoQuotedAtom      String
hi def link cocoEscape          SpecialChar
hi def link cocoVariable        Identifier
hi def link cocoAnonymous       Special
hi def link cocoAtom            Constant
hi def link cocoFunctor         Function
hi def link cocoHead            Function
hi def link cocoConstant        Boolean
hi def link cocoBuiltin         Special
hi def link cocoDistribution    Type
hi def link cocoBadDistribution Error
hi def link cocoDirective       PreProc
hi def link cocoBuiltinDeclName Function
hi def link cocoBuiltinType     Type
hi def link cocoBuiltinKind     StorageClass
hi def link cocoOperator        Operator
hi def link cocoNeck            Keyword
hi def link cocoProbability     Keyword
hi def link cocoTilde           Keyword
hi def link cocoNegation        Keyword
hi def link cocoUnsupported     Error
hi def link cocoDelimiter       Delimiter
hi def link cocoEnd             Delimiter

let b:current_syntax = 'coco'

let &cpo = s:cpo_save
unlet s:cpo_save
