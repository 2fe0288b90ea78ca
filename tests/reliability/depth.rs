//! Every nesting shape of issue 14 (item 1), generated at 10^5 and 10^6 levels, through the three doors that
//! do not need the `coco` binary: the compiler as `coco query` drives it (the driver, then grounding and
//! compilation on their large-stack thread), the REPL session (the clause typed as one line, then the query)
//! and the language server (the file opened as a document, then a hover, then shutdown). Each nesting must
//! end with one E0018 at the clause and nothing else (the long conjunction with none), and the language
//! server must go on answering. The `coco`
//! subcommands at the same depths are runtime/cli/tests/reliability.rs.
//!
//! The trials run on the test harness's ordinary threads (no big stack), so a recursion on the depth
//! anywhere on these paths overflows and fails the suite.

use super::shapes::{shapes, Shape};
use coco_cli::session::Session;
use coco_eval::query::{self, QueryRequest};
use coco_grammar::SourceMap;
use serde_json::{json, Value};

/// The depths of the trials: where the files overflowed (12k-33k) is well below both.
pub const DEPTHS: [usize; 2] = [100_000, 1_000_000];

/// The error codes of a list of diagnostics.
fn error_codes(diagnostics: &[coco_grammar::Diagnostic]) -> Vec<&'static str> {
    diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.code.as_str())
        .collect()
}

/// Through the driver and the compiler, as `coco query` runs a file.
pub fn compiled(depth: usize) -> Result<(), String> {
    for Shape {
        name: shape,
        text,
        too_deep,
    } in shapes(depth)
    {
        let sources = SourceMap::single(format!("{shape}.pl"), text.as_str());
        let (compiled, diagnostics) = query::compile(&sources, &QueryRequest::default());
        let errors = error_codes(&diagnostics);
        let expected: &[&str] = if too_deep { &["E0018"] } else { &[] };
        if errors != expected || compiled.is_some() == too_deep {
            return Err(format!(
                "{shape} at {depth}: errors {errors:?}, expected {expected:?}"
            ));
        }
    }
    Ok(())
}

/// Typed at the REPL: the clauses as one line each, then the query; the session stays usable.
pub fn repl(depth: usize) -> Result<(), String> {
    for Shape {
        name: shape,
        text,
        too_deep,
    } in shapes(depth)
    {
        let mut session = Session::new();
        let mut printed = String::new();
        for line in text.lines().filter(|line| !line.starts_with("query(")) {
            printed.push_str(&session.eval_line(line).0);
        }
        if printed.contains("error[E0018]") != too_deep {
            return Err(format!(
                "{shape} at {depth}: the REPL printed E0018 {}: {}",
                if too_deep { "not" } else { "by mistake" },
                cut(&printed)
            ));
        }
        // The deep clause was not added; the facts were, and the session answers.
        let answer = session.eval_line("0.5::c.").0 + &session.eval_line("c").0;
        if !answer.contains("c: 0.500000000000") {
            return Err(format!(
                "{shape} at {depth}: the session after the deep clause: {}",
                cut(&answer)
            ));
        }
    }
    Ok(())
}

/// Opened in the language server: one E0018 published, and the hover and shutdown after it answered.
pub fn language_server(depth: usize) -> Result<(), String> {
    for Shape {
        name: shape,
        text,
        too_deep,
    } in shapes(depth)
    {
        let uri = format!("file:///deep/{shape}.coco");
        let frames = [
            json!({ "jsonrpc": "2.0", "id": 1, "method": "initialize", "params": { "capabilities": {} } }),
            json!({ "jsonrpc": "2.0", "method": "initialized", "params": {} }),
            json!({ "jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {
                "textDocument": { "uri": uri, "languageId": "coco", "version": 1, "text": text } } }),
            json!({ "jsonrpc": "2.0", "id": 2, "method": "textDocument/hover", "params": {
                "textDocument": { "uri": uri }, "position": { "line": 0, "character": 8 } } }),
            json!({ "jsonrpc": "2.0", "id": 3, "method": "textDocument/documentSymbol", "params": {
                "textDocument": { "uri": uri } } }),
            json!({ "jsonrpc": "2.0", "id": 4, "method": "shutdown", "params": null }),
            json!({ "jsonrpc": "2.0", "method": "exit", "params": null }),
        ];
        let replies = serve(&frames)?;
        let published: Vec<&Value> = replies
            .iter()
            .filter(|reply| reply["method"] == "textDocument/publishDiagnostics")
            .flat_map(|reply| {
                reply["params"]["diagnostics"]
                    .as_array()
                    .into_iter()
                    .flatten()
            })
            .collect();
        let codes: Vec<&str> = published
            .iter()
            .filter_map(|diagnostic| diagnostic["code"].as_str())
            .filter(|code| code.starts_with('E'))
            .collect();
        let expected: &[&str] = if too_deep { &["E0018"] } else { &[] };
        if codes != expected {
            return Err(format!(
                "{shape} at {depth}: published errors {codes:?}, expected {expected:?}"
            ));
        }
        for id in [2, 3, 4] {
            let answered = replies
                .iter()
                .any(|reply| reply["id"] == id && reply.get("error").is_none());
            if !answered {
                return Err(format!("{shape} at {depth}: request {id} got no answer"));
            }
        }
    }
    Ok(())
}

/// Runs the language server on these frames (in memory, no stdlib folder); its replies.
pub fn serve(frames: &[Value]) -> Result<Vec<Value>, String> {
    let mut input = Vec::new();
    for frame in frames {
        let body = frame.to_string();
        input.extend_from_slice(format!("Content-Length: {}\r\n\r\n", body.len()).as_bytes());
        input.extend_from_slice(body.as_bytes());
    }
    let mut output = Vec::new();
    let config = coco_lsp::ServerConfig { stdlib_dir: None };
    coco_lsp::serve_with(&config, input.as_slice(), &mut output)
        .map_err(|error| format!("the server failed: {error}"))?;
    let text = String::from_utf8_lossy(&output);
    let mut replies = Vec::new();
    for part in text.split("Content-Length: ").skip(1) {
        let body = part.split_once("\r\n\r\n").map_or("", |(_, body)| body);
        replies.push(
            serde_json::from_str(body).map_err(|error| format!("a reply is not JSON: {error}"))?,
        );
    }
    Ok(replies)
}

/// The first 300 characters of a long text, for a failure message.
fn cut(text: &str) -> String {
    text.chars().take(300).collect()
}
