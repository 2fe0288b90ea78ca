//! The language features as an editor asks for them: LSP requests framed as on the wire, served in-process
//! by `coco_lsp::serve_with` over in-memory streams, the answers read back from the output frames.
//!
//! One session opens a constitution in a temporary workspace whose `coco.toml` names a GeoJSON map, and
//! asks: go to definition of a builtin (which must land in the stdlib copy written to the configured cache
//! folder, at the builtin's declaration, not in the build machine's checkout), hover on a distribution,
//! on `~`, `::` and `doubt_feature`, completion (distributions first after `~`, the map's tags, snippets),
//! find references and rename of a predicate.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use coco_lsp::{serve_with, ServerConfig};
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

const CONSTITUTION: &str = "\
doubt_feature(controller, {tuning_0, tuning_1}).
0.9::allowed(X) :- distance(X, school) > 5.0.
speed(z) ~ normal(0.5, 0.1).
constitution(X, z) :- allowed(X), speed(z) < 1.0.
query(constitution(c, z)).
v(z) ~ ";

const MAP: &str = r#"{"type": "FeatureCollection", "features": [
  {"type": "Feature", "properties": {"tag": "school"},
   "geometry": {"type": "Polygon", "coordinates": [[[0,0],[4,0],[4,3],[0,0]]]}},
  {"type": "Feature", "properties": {"tag": "river"},
   "geometry": {"type": "LineString", "coordinates": [[0,5],[9,5]]}}]}"#;

fn frame(message: &Value) -> String {
    let body = message.to_string();
    format!("Content-Length: {}\r\n\r\n{body}", body.len())
}

fn request(id: i64, method: &str, params: Value) -> String {
    frame(&json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}))
}

fn notify(method: &str, params: Value) -> String {
    frame(&json!({"jsonrpc": "2.0", "method": method, "params": params}))
}

/// Every frame of the server's output.
fn frames(output: &[u8]) -> Vec<Value> {
    let mut reader = BufReader::new(output);
    let mut frames = Vec::new();
    loop {
        let mut length = None;
        loop {
            let mut line = String::new();
            if reader.read_line(&mut line).unwrap() == 0 {
                return frames;
            }
            let line = line.trim_end();
            if line.is_empty() {
                break;
            }
            if let Some(value) = line.strip_prefix("Content-Length: ") {
                length = value.parse::<usize>().ok();
            }
        }
        let mut body = vec![0; length.unwrap()];
        reader.read_exact(&mut body).unwrap();
        frames.push(serde_json::from_slice(&body).unwrap());
    }
}

fn response(frames: &[Value], id: i64) -> Value {
    frames
        .iter()
        .find(|frame| frame["id"] == json!(id))
        .unwrap_or_else(|| panic!("no response {id} in {frames:?}"))
        .clone()
}

fn temporary_folder(name: &str) -> PathBuf {
    let folder = std::env::temp_dir().join(format!("coco-lsp-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).unwrap();
    folder
}

fn uri_of(path: &Path) -> String {
    format!("file://{}", path.display())
}

fn position(line: u32, character: u32) -> Value {
    json!({"line": line, "character": character})
}

fn at(uri: &str, line: u32, character: u32) -> Value {
    json!({"textDocument": {"uri": uri}, "position": position(line, character)})
}

fn hover_text(frames: &[Value], id: i64) -> String {
    response(frames, id)["result"]["contents"]["value"]
        .as_str()
        .unwrap_or("")
        .to_string()
}

#[test]
fn an_editor_asks_for_definitions_hovers_completions_references_and_renames() {
    let workspace = temporary_folder("workspace");
    let cache = temporary_folder("cache");
    std::fs::write(workspace.join("city.geojson"), MAP).unwrap();
    std::fs::write(
        workspace.join("coco.toml"),
        "[map]\npath = \"city.geojson\"\n",
    )
    .unwrap();
    let constitutions = workspace.join("rules");
    std::fs::create_dir_all(&constitutions).unwrap();
    let uri = uri_of(&constitutions.join("city.coco"));
    let input = [
        request(1, "initialize", json!({"capabilities": {}})),
        notify("initialized", json!({})),
        notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "coco", "version": 1, "text": CONSTITUTION}}),
        ),
        // `distance` on line 1.
        request(2, "textDocument/definition", at(&uri, 1, 22)),
        // `normal`, `~`, `::`, `doubt_feature`.
        request(3, "textDocument/hover", at(&uri, 2, 12)),
        request(4, "textDocument/hover", at(&uri, 2, 9)),
        request(5, "textDocument/hover", at(&uri, 1, 3)),
        request(6, "textDocument/hover", at(&uri, 0, 3)),
        // After the last line's `~`.
        request(7, "textDocument/completion", at(&uri, 5, 7)),
        // `allowed`: references without and with its head, then a rename.
        request(
            8,
            "textDocument/references",
            json!({"textDocument": {"uri": uri}, "position": position(3, 24), "context": {"includeDeclaration": false}}),
        ),
        request(
            9,
            "textDocument/references",
            json!({"textDocument": {"uri": uri}, "position": position(3, 24), "context": {"includeDeclaration": true}}),
        ),
        request(10, "textDocument/prepareRename", at(&uri, 1, 6)),
        request(
            11,
            "textDocument/rename",
            json!({"textDocument": {"uri": uri}, "position": position(1, 6), "newName": "permitted"}),
        ),
        // A builtin cannot be renamed.
        request(
            12,
            "textDocument/rename",
            json!({"textDocument": {"uri": uri}, "position": position(1, 22), "newName": "far"}),
        ),
        request(13, "shutdown", Value::Null),
        notify("exit", Value::Null),
    ]
    .concat();
    let config = ServerConfig {
        stdlib_dir: Some(cache.join("stdlib")),
    };
    let mut output = Vec::new();
    serve_with(&config, input.as_bytes(), &mut output).unwrap();
    let frames = frames(&output);

    let initialize = response(&frames, 1);
    let capabilities = &initialize["result"]["capabilities"];
    assert_eq!(capabilities["referencesProvider"], json!(true));
    assert_eq!(
        capabilities["renameProvider"]["prepareProvider"],
        json!(true)
    );

    // The definition is in the cache copy, at `distance`'s declaration.
    let definition = response(&frames, 2)["result"].clone();
    let target = definition["uri"].as_str().unwrap();
    let cached = cache.join("stdlib").join("spatial.coco");
    let cached = cached.canonicalize().unwrap();
    assert_eq!(target, uri_of(&cached));
    let text = std::fs::read_to_string(&cached).unwrap();
    let line = definition["range"]["start"]["line"].as_u64().unwrap() as usize;
    let character = definition["range"]["start"]["character"].as_u64().unwrap() as usize;
    let declared = text.lines().nth(line).unwrap();
    assert!(declared[character..].starts_with("distance("), "{declared}");

    assert!(hover_text(&frames, 3).contains("standard deviation"));
    assert!(hover_text(&frames, 4).contains("distributional clause"));
    assert!(hover_text(&frames, 5).contains("probability annotation"));
    assert!(hover_text(&frames, 6).contains("doubt feature"));

    let items = response(&frames, 7)["result"].as_array().unwrap().clone();
    let sort_of = |label: &str| {
        items
            .iter()
            .find(|item| item["label"] == json!(label))
            .and_then(|item| item["sortText"].as_str())
            .map(str::to_string)
    };
    let first = items
        .iter()
        .min_by_key(|item| item["sortText"].as_str().unwrap_or("~").to_string())
        .unwrap();
    assert!(
        ["normal", "uniform", "beta", "exponential"].contains(&first["label"].as_str().unwrap()),
        "{first}"
    );
    assert!(sort_of("school").is_some() && sort_of("river").is_some());
    assert!(sort_of("allowed").is_some());
    let snippet = items
        .iter()
        .find(|item| item["label"] == json!("distributional clause"))
        .unwrap();
    assert_eq!(snippet["insertTextFormat"], json!(2));

    let lines = |id: i64| -> Vec<u64> {
        response(&frames, id)["result"]
            .as_array()
            .unwrap()
            .iter()
            .map(|location| location["range"]["start"]["line"].as_u64().unwrap())
            .collect()
    };
    assert_eq!(lines(8), [3]);
    assert_eq!(lines(9), [1, 3]);
    assert_eq!(response(&frames, 10)["result"]["start"], position(1, 5));
    let edits = response(&frames, 11)["result"]["changes"][&uri].clone();
    let edits = edits.as_array().unwrap();
    assert_eq!(edits.len(), 2);
    assert!(edits
        .iter()
        .all(|edit| edit["newText"] == json!("permitted")));
    assert!(response(&frames, 12)["error"]["message"]
        .as_str()
        .unwrap()
        .contains("only a predicate"));
    let _ = std::fs::remove_dir_all(&workspace);
    let _ = std::fs::remove_dir_all(&cache);
}
