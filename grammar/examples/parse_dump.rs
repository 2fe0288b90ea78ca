//! Prints the parse tree and diagnostics of a file: `cargo run -p coco-grammar --example parse_dump FILE`.

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: parse_dump FILE");
        std::process::exit(2);
    };
    let source = match std::fs::read_to_string(&path) {
        Ok(source) => source,
        Err(error) => {
            eprintln!("error: cannot read '{path}': {error}");
            std::process::exit(2);
        }
    };
    let (file, diagnostics) = coco_grammar::parse(coco_grammar::FileId::default(), &source);
    print!("{}", coco_grammar::print::dump(&file));
    println!("---");
    print!("{}", coco_grammar::print::program(&file));
    let index = coco_grammar::LineIndex::new(&source);
    for diagnostic in diagnostics {
        let (line, column) = index.line_col(diagnostic.span.start);
        println!(
            "{line}:{column}: {}[{}]: {} {:?}",
            diagnostic.severity.as_str(),
            diagnostic.code,
            diagnostic.message,
            diagnostic.help
        );
    }
}
