" Indentation of CoCo constitutions (.coco): a clause's body goes one level in after a head ending in `:-`,
" continues there while lines end in `,` or `;`, and returns to column 0 after the line that ends the clause
" with `.`. Comments keep the indentation of the line before.
if exists('b:did_indent')
  finish
endif
let b:did_indent = 1

setlocal indentexpr=GetCocoIndent()
setlocal indentkeys=!^F,o,O,0=.
setlocal autoindent

let b:undo_indent = 'setlocal indentexpr< indentkeys< autoindent<'

if exists('*GetCocoIndent')
  finish
endif

" The line without a trailing `%` comment and trailing blanks.
function! s:Code(lnum) abort
  return substitute(getline(a:lnum), '\s*%.*$', '', '')
endfunction

function! GetCocoIndent() abort
  let previous = prevnonblank(v:lnum - 1)
  if previous == 0
    return 0
  endif
  let code = s:Code(previous)
  if code =~# ':-\s*$'
    return shiftwidth()
  endif
  if code =~# '\.\s*$'
    return 0
  endif
  if code =~# '[,;(]\s*$'
    return indent(previous) == 0 ? shiftwidth() : indent(previous)
  endif
  return indent(previous)
endfunction
