" Vim filetype detection for CoCo constitutions (.coco).
autocmd BufRead,BufNewFile *.coco setfiletype coco
