//! Compiles the generated tree-sitter parser (`editors/tree-sitter-coco/src/parser.c`, committed) into a
//! static library, so the Rust tests can load the same grammar that the editors use. The grammar has no
//! external scanner, so parser.c is the only C file; `src/tree_sitter/parser.h` is its one header.

use std::path::PathBuf;

fn main() {
    // The manifest folder at run time, not `env!` at the build script's compile time: a build script
    // compiled in another checkout (a copied target folder) must still compile this checkout's parser.
    let manifest_dir = std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default();
    let grammar_src = PathBuf::from(manifest_dir).join("../../src");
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
