" Filetype settings for CoCo constitutions (.coco): comments and formatting, as ProbLog/Prolog files use.
if exists('b:did_ftplugin')
  finish
endif
let b:did_ftplugin = 1

" `%` line comments (and `%!` doc comments, continued on Enter and by `gq`), `/* */` block comments.
setlocal commentstring=%\ %s
setlocal comments=:%!,:%,s1:/*,mb:*,ex:*/
setlocal formatoptions-=t formatoptions+=croql
" Clause bodies are indented by four spaces, as in the examples.
setlocal expandtab shiftwidth=4 softtabstop=4
" `gf` on a predicate name is meaningless; `-` and `:` are not part of a word.
setlocal iskeyword=@,48-57,_

let b:undo_ftplugin = 'setlocal commentstring< comments< formatoptions< expandtab< shiftwidth< softtabstop< iskeyword<'
