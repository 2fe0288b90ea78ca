//! A property trial of the whole front end as the CLI runs it: for random text (random bytes made UTF-8,
//! biased towards the language's own characters, line separators and multi-byte characters), checking and
//! rendering the diagnostics as text and as JSON never panics, and the JSON positions are 1-based.
//!
//! It runs inside the libtest-mimic harness through proptest's `TestRunner`, since a `harness = false`
//! crate has no `#[test]` functions.

use coco_compiler::FrontConfig;
use coco_eval::render::{json_diagnostics, render_json, render_text};
use coco_grammar::SourceMap;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

fn piece() -> impl Strategy<Value = String> {
    let interesting = vec![
        "a",
        "X",
        "(",
        ")",
        ",",
        ".",
        ":-",
        "::",
        ";",
        "~",
        "\\+",
        "'",
        "\"",
        "%",
        "/*",
        "*/",
        " ",
        "\n",
        "\r\n",
        "\r",
        "\t",
        "\u{0B}",
        "\u{0C}",
        "\u{85}",
        "\u{2028}",
        "é",
        "😀",
        "0.5",
        "normal(1, 2)",
    ];
    prop_oneof![
        3 => proptest::sample::select(interesting).prop_map(str::to_string),
        1 => proptest::collection::vec(any::<u8>(), 0..4).prop_map(|bytes| String::from_utf8_lossy(&bytes).into_owned()),
    ]
}

/// Runs the property; `Err` holds proptest's report with the minimal failing input.
pub fn render_never_panics() -> Result<(), String> {
    let mut runner = TestRunner::new(Config {
        cases: 256,
        failure_persistence: None,
        ..Config::default()
    });
    let strategy = proptest::collection::vec(piece(), 0..80).prop_map(|pieces| pieces.concat());
    runner
        .run(&strategy, |source| {
            let sources = SourceMap::single("fuzz.coco", source.clone());
            let diagnostics = coco_compiler::analyse(&sources, &FrontConfig::default()).diagnostics;
            let text = render_text(&diagnostics, &sources, true);
            let json = render_json(&diagnostics, &sources);
            prop_assert_eq!(diagnostics.is_empty(), text.is_empty());
            prop_assert!(
                serde_json::from_str::<serde_json::Value>(&json).is_ok(),
                "invalid JSON: {}",
                json
            );
            for record in json_diagnostics(&diagnostics, &sources) {
                prop_assert!(
                    record.line >= 1 && record.column >= 1,
                    "position {:?}",
                    record
                );
                prop_assert!((record.end_line, record.end_column) >= (record.line, record.column));
            }
            Ok(())
        })
        .map_err(|error| error.to_string())
}
