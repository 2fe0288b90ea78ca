//! The wire format of the language server: JSON-RPC messages framed by a `Content-Length` header, read
//! from any `BufRead` and written to any `Write`.
//!
//! Reading is done here rather than by lsp-server's stdio transport because that one ends the connection
//! at the first malformed message (its reader thread returns the error) and allocates whatever a
//! `Content-Length` header asks for. This reader turns every problem it can step over into a
//! [`Incoming::Malformed`] that the server answers with a JSON-RPC error, and goes on with the next
//! message: a header block without a length, a length that is not a number or exceeds
//! [`MAX_MESSAGE_BYTES`] (whose body is skipped, not stored), a body that is not UTF-8 or not JSON, or
//! JSON that is not a request, notification or response. Only the end of the input (or an IO error)
//! ends the stream. A message is classified by its fields, as JSON-RPC defines it: a `method` with an `id`
//! is a request, a `method` without one a notification, an `id` with a `result` or `error` a response.

use lsp_server::{Message, Notification, Request, RequestId};
use serde_json::Value;
use std::io::{self, BufRead, Read, Write};

/// The largest message body the server reads (a constitution is a few kilobytes; this is generous).
pub const MAX_MESSAGE_BYTES: usize = 64 * 1024 * 1024;

/// The longest header line the server reads before giving up on it.
const MAX_HEADER_LINE_BYTES: u64 = 8 * 1024;

/// What one frame of the input holds.
#[derive(Debug)]
pub enum Incoming {
    Request(Request),
    Notification(Notification),
    /// A response to a request of the server (it sends none, so these are dropped).
    Response,
    /// Something that is not a message; `id` is the request's id when one could be read (else null).
    Malformed {
        id: Value,
        code: i32,
        reason: String,
    },
}

const PARSE_ERROR: i32 = lsp_server::ErrorCode::ParseError as i32;
const INVALID_REQUEST: i32 = lsp_server::ErrorCode::InvalidRequest as i32;

fn malformed(id: Value, code: i32, reason: impl Into<String>) -> Incoming {
    Incoming::Malformed {
        id,
        code,
        reason: reason.into(),
    }
}

/// Reads the next frame; `Ok(None)` at the end of the input.
pub fn read(input: &mut impl BufRead) -> io::Result<Option<Incoming>> {
    let mut content_length: Option<Result<usize, String>> = None;
    let mut n_header_lines = 0;
    loop {
        let mut line = Vec::new();
        let n_read = input
            .by_ref()
            .take(MAX_HEADER_LINE_BYTES)
            .read_until(b'\n', &mut line)?;
        if n_read == 0 {
            return Ok(None);
        }
        let line = String::from_utf8_lossy(&line);
        let line = line.trim_end_matches(['\r', '\n']);
        if line.is_empty() {
            if n_header_lines == 0 {
                // A stray blank line between messages.
                continue;
            }
            break;
        }
        n_header_lines += 1;
        if let Some((name, value)) = line.split_once(':') {
            if name.trim().eq_ignore_ascii_case("content-length") {
                content_length = Some(
                    value
                        .trim()
                        .parse::<usize>()
                        .map_err(|_| format!("bad Content-Length header `{}`", value.trim())),
                );
            }
        }
    }
    let length = match content_length {
        None => {
            return Ok(Some(malformed(
                Value::Null,
                PARSE_ERROR,
                "message without a Content-Length header",
            )))
        }
        Some(Err(reason)) => return Ok(Some(malformed(Value::Null, PARSE_ERROR, reason))),
        Some(Ok(length)) => length,
    };
    if length > MAX_MESSAGE_BYTES {
        let n_skipped = io::copy(&mut input.by_ref().take(length as u64), &mut io::sink())?;
        if n_skipped < length as u64 {
            return Ok(None);
        }
        return Ok(Some(malformed(
            Value::Null,
            PARSE_ERROR,
            format!("message of {length} bytes exceeds the limit of {MAX_MESSAGE_BYTES}"),
        )));
    }
    let mut body = vec![0; length];
    if let Err(error) = input.read_exact(&mut body) {
        return match error.kind() {
            io::ErrorKind::UnexpectedEof => Ok(None),
            _ => Err(error),
        };
    }
    let Ok(text) = String::from_utf8(body) else {
        return Ok(Some(malformed(
            Value::Null,
            PARSE_ERROR,
            "message body is not UTF-8",
        )));
    };
    Ok(Some(classify(&text)))
}

/// Turns a message body into a request, notification or response.
fn classify(text: &str) -> Incoming {
    let value: Value = match serde_json::from_str(text) {
        Ok(value) => value,
        Err(error) => {
            return malformed(Value::Null, PARSE_ERROR, format!("invalid JSON: {error}"));
        }
    };
    let Value::Object(mut object) = value else {
        return malformed(
            Value::Null,
            INVALID_REQUEST,
            "a message must be a JSON object",
        );
    };
    let raw_id = object.remove("id");
    let params = object.remove("params").unwrap_or(Value::Null);
    let Some(method) = object.remove("method") else {
        if raw_id.is_some() && (object.contains_key("result") || object.contains_key("error")) {
            return Incoming::Response;
        }
        return malformed(
            raw_id.unwrap_or(Value::Null),
            INVALID_REQUEST,
            "a message needs a `method` (or is a response with `result` or `error`)",
        );
    };
    let echo_id = raw_id.clone().unwrap_or(Value::Null);
    let Value::String(method) = method else {
        return malformed(echo_id, INVALID_REQUEST, "`method` must be a string");
    };
    let Some(raw_id) = raw_id else {
        return Incoming::Notification(Notification { method, params });
    };
    match serde_json::from_value::<RequestId>(raw_id) {
        Ok(id) => Incoming::Request(Request { id, method, params }),
        Err(_) => malformed(
            echo_id,
            INVALID_REQUEST,
            "a request id must be a 32-bit integer or a string",
        ),
    }
}

/// Writes one message with its header and flushes.
pub fn write(output: &mut impl Write, message: Message) -> io::Result<()> {
    message.write(output)
}

/// Writes an error response whose id may be null (lsp-server's `Response` cannot say that).
pub fn write_error(output: &mut impl Write, id: Value, code: i32, reason: &str) -> io::Result<()> {
    let body = serde_json::json!({
        "jsonrpc": "2.0",
        "id": id,
        "error": { "code": code, "message": reason },
    })
    .to_string();
    write!(output, "Content-Length: {}\r\n\r\n{body}", body.len())?;
    output.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(body: &str) -> String {
        format!("Content-Length: {}\r\n\r\n{body}", body.len())
    }

    fn read_all(input: &str) -> Result<Vec<Incoming>, String> {
        let mut reader = io::BufReader::new(input.as_bytes());
        let mut frames = Vec::new();
        while let Some(incoming) = read(&mut reader).map_err(|error| error.to_string())? {
            frames.push(incoming);
        }
        Ok(frames)
    }

    #[test]
    fn every_kind_of_frame_is_classified() -> Result<(), String> {
        let input = [
            frame(r#"{"jsonrpc":"2.0","id":1,"method":"initialize","params":{}}"#),
            frame(r#"{"jsonrpc":"2.0","method":"initialized"}"#),
            frame(r#"{"jsonrpc":"2.0","id":7,"result":null}"#),
            frame("{not json"),
            frame("[1, 2]"),
            frame(r#"{"id":3,"method":5}"#),
            frame(r#"{"id":1.5,"method":"hover"}"#),
            "X-Other: 1\r\n\r\n".to_string(),
            "Content-Length: lots\r\n\r\n".to_string(),
            frame(r#"{"id":"a","method":"shutdown"}"#),
        ]
        .concat();
        let frames = read_all(&input)?;
        let kinds: Vec<String> = frames
            .iter()
            .map(|incoming| match incoming {
                Incoming::Request(request) => format!("request {} {}", request.id, request.method),
                Incoming::Notification(notification) => {
                    format!("notification {}", notification.method)
                }
                Incoming::Response => "response".to_string(),
                Incoming::Malformed { id, code, .. } => format!("malformed {id} {code}"),
            })
            .collect();
        assert_eq!(
            kinds,
            [
                "request 1 initialize",
                "notification initialized",
                "response",
                "malformed null -32700",
                "malformed null -32600",
                "malformed 3 -32600",
                "malformed 1.5 -32600",
                "malformed null -32700",
                "malformed null -32700",
                "request \"a\" shutdown",
            ]
        );
        Ok(())
    }

    #[test]
    fn an_oversized_body_is_skipped_and_a_truncated_one_ends_the_stream() -> Result<(), String> {
        let oversized = format!("Content-Length: {}\r\n\r\n", MAX_MESSAGE_BYTES + 1);
        let frames = read_all(&oversized)?;
        assert!(frames.is_empty(), "{frames:?}");
        let truncated = "Content-Length: 50\r\n\r\n{\"id\":1";
        assert!(read_all(truncated)?.is_empty());
        Ok(())
    }
}
