//! Compiles the generated tree-sitter parser (`editors/tree-sitter-coco/src/parser.c`, committed) into a
//! static library, so the Rust tests can load the same grammar that the editors use. The grammar has no
//! external scanner, so parser.c is the only C file; `src/tree_sitter/parser.h` is its one header.

use std::path::PathBuf;

fn main() {
    let grammar_src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../src");
    let parser_c = grammar_src.join("parser.c");
    println!("cargo:rerun-if-changed={}", parser_c.display());
    cc::Build::new()
        .std("c11")
        .include(&grammar_src)
        .file(&parser_c)
        // The generated tables trip warnings that are not ours to fix (unused parameters, ...).
        .warnings(false)
        .compile("tree-sitter-coco");
}
