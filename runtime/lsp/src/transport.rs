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
//! ends the stream.
//!
//! The reader resynchronises after a bad frame: a `Content-Length` header glued to the end of the
//! previous line (after a frame whose length was unreadable, its body runs into the next header) is found
//! anywhere in the line, and a body that is not JSON but holds the start of a later frame (its length was
//! too large, so it swallowed the next messages) is cut there and the rest is read again as input
//! ([`Framed`] keeps it). What cannot be recovered without a timeout: a length larger than everything the
//! client will ever send blocks until the client closes the stream. A message is classified by its fields, as JSON-RPC defines it: a `method` with an `id`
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

/// An input stream with bytes pushed back in front of it (the rest of a body that held later frames).
pub struct Framed<R> {
    inner: R,
    pending: Vec<u8>,
    position: usize,
}

impl<R: BufRead> Framed<R> {
    pub fn new(inner: R) -> Framed<R> {
        Framed {
            inner,
            pending: Vec::new(),
            position: 0,
        }
    }

    fn push_back(&mut self, bytes: &[u8]) {
        let mut rest = bytes.to_vec();
        rest.extend_from_slice(&self.pending[self.position..]);
        self.pending = rest;
        self.position = 0;
    }
}

impl<R: BufRead> Read for Framed<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let available = self.fill_buf()?;
        let n = available.len().min(buf.len());
        buf[..n].copy_from_slice(&available[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl<R: BufRead> BufRead for Framed<R> {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        if self.position < self.pending.len() {
            return Ok(&self.pending[self.position..]);
        }
        self.inner.fill_buf()
    }

    fn consume(&mut self, amount: usize) {
        if self.position < self.pending.len() {
            self.position = (self.position + amount).min(self.pending.len());
            if self.position == self.pending.len() {
                self.pending.clear();
                self.position = 0;
            }
        } else {
            self.inner.consume(amount);
        }
    }
}

/// The byte offset of the last `Content-Length:` in a header line (case-insensitive).
fn content_length_at(line: &str) -> Option<usize> {
    line.to_ascii_lowercase().rfind("content-length:")
}

/// Reads the next frame; `Ok(None)` at the end of the input.
pub fn read<R: BufRead>(input: &mut Framed<R>) -> io::Result<Option<Incoming>> {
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
        if let Some(at) = content_length_at(line) {
            let value = line[at + "content-length:".len()..].trim();
            content_length = Some(
                value
                    .parse::<usize>()
                    .map_err(|_| format!("bad Content-Length header `{value}`")),
            );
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
    // A body that holds the start of a later frame swallowed it (its length was too large): cut it there
    // when it is not JSON as a whole, and read the rest again.
    if serde_json::from_slice::<serde::de::IgnoredAny>(&body).is_err() {
        let lowered = body.to_ascii_lowercase();
        if let Some(at) = lowered
            .windows(b"content-length:".len())
            .position(|window| window == b"content-length:")
        {
            input.push_back(&body[at..]);
            return Ok(Some(malformed(
                Value::Null,
                PARSE_ERROR,
                "message shorter than its Content-Length (the next message started inside it)",
            )));
        }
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
        let mut reader = Framed::new(io::BufReader::new(input.as_bytes()));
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

    fn kinds(frames: &[Incoming]) -> Vec<String> {
        frames
            .iter()
            .map(|incoming| match incoming {
                Incoming::Request(request) => format!("request {}", request.method),
                Incoming::Notification(notification) => {
                    format!("notification {}", notification.method)
                }
                Incoming::Response => "response".to_string(),
                Incoming::Malformed { .. } => "malformed".to_string(),
            })
            .collect()
    }

    #[test]
    fn the_stream_resynchronises_after_a_bad_length() -> Result<(), String> {
        // An unreadable length: its body runs into the next header, which is still found.
        let bad_number = [
            "Content-Length: abc\r\n\r\n{\"jsonrpc\":\"2.0\",\"method\":\"lost\"}".to_string(),
            frame(r#"{"jsonrpc":"2.0","id":1,"method":"hover"}"#),
            frame(r#"{"jsonrpc":"2.0","method":"exit"}"#),
        ]
        .concat();
        assert_eq!(
            kinds(&read_all(&bad_number)?),
            ["malformed", "request hover", "notification exit"]
        );
        // A length larger than its body: the frames it swallowed are read again.
        let body = r#"{"jsonrpc":"2.0","method":"short"}"#;
        let next = frame(r#"{"jsonrpc":"2.0","id":2,"method":"shutdown"}"#);
        let padding = frame(r#"{"jsonrpc":"2.0","method":"exit"}"#);
        let too_long = format!(
            "Content-Length: {}\r\n\r\n{body}{next}{padding}",
            body.len() + next.len()
        );
        assert_eq!(
            kinds(&read_all(&too_long)?),
            ["malformed", "request shutdown", "notification exit"]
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
