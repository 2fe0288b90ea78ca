//! Scratch driver: grounds, compiles and evaluates a file's queries (no map inputs).

fn main() {
    let path = std::env::args().nth(1).unwrap_or_default();
    let source = std::fs::read_to_string(&path).unwrap_or_default();
    let (file, diags) = coco_grammar::parse(&source);
    for d in &diags {
        println!("parse: {} {} {:?}", d.code, d.message, d.span);
    }
    let spatial = "
:- builtin(over(location, tag), probability).
:- builtin(distance(location, tag), normal).
";
    let (stdlib, _) = coco_grammar::parse(spatial);
    let decls: Vec<&coco_grammar::ast::BuiltinDecl> = stdlib
        .items
        .iter()
        .filter_map(|i| match i {
            coco_grammar::ast::Item::Builtin(b) => Some(b),
            _ => None,
        })
        .collect();
    let kinds = coco_compiler::inference::builtin_kinds(&decls);
    let (compiled, diags) = coco_compiler::inference::compile(&file, &kinds, &Default::default());
    for d in &diags {
        println!(
            "{} {} {} {:?} {:?}",
            d.severity.as_str(),
            d.code,
            d.message,
            d.label,
            d.span
        );
    }
    if let Some(compiled) = compiled {
        if std::env::var("DUMP").is_ok() {
            println!("{}", compiled.ground_text);
            println!("{}", compiled.circuit.dump());
        }
        let values = compiled.circuit.evaluate(&vec![0.5; compiled.inputs.len()]);
        for (q, p) in compiled.queries.iter().zip(compiled.probabilities(&values)) {
            println!("{}: {:.10}", q.text, p);
        }
        println!("nodes {}", compiled.circuit.n_nodes());
    }
}
