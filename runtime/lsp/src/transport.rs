//! The wire format of the language server: JSON-RPC messages framed by a `Content-Length` header, read
//! from any `BufRead` and written to any `Write`.
//!
//! Reading is done here rather than by lsp-server's stdio transport because that one ends the connection
//! at the first malformed message (its reader thread returns the error) and allocates whatever a
//! `Content-Length` header asks for. This reader turns every problem it can step over into a
//! [`Incoming::Malformed`] that the server answers with a JSON-RPC error (and logs), and goes on with the
//! next message: a header block without a length, a length that is not a number or exceeds
//! [`MAX_MESSAGE_BYTES`], a body shorter than its length, a body that is not UTF-8 or not JSON, or JSON
//! that is not a request, notification or response. Only the end of the input (or an IO error) ends the
//! stream; input that ends inside a body is reported first.
//!
//! The reader resynchronises after a bad frame. A frame whose length is missing, unreadable or over the
//! limit is answered at once, and its body is skipped up to the next `Content-Length:` (matched byte by
//! byte as the input arrives, so nothing of it is stored and a huge length swallows nothing). A body is
//! read as it arrives, never allocated whole up front; when it is shorter than its length, the next
//! frame's header turns up inside it: as soon as the bytes before a `Content-Length:` are a complete JSON
//! value, the frame is answered as too short and the header and everything after it are read again as
//! input ([`Framed`] keeps them), without waiting for the bytes the length still claims. A message is
//! classified by its fields, as JSON-RPC defines it: a `method` with an `id` is a request, a `method`
//! without one a notification, an `id` with a `result` or `error` a response.

use lsp_server::{Message, Notification, Request, RequestId};
use serde_json::Value;
use std::io::{self, BufRead, Read, Write};

/// The largest message body the server reads (a constitution is a few kilobytes; this is generous).
pub const MAX_MESSAGE_BYTES: usize = 64 * 1024 * 1024;

/// The header name that starts every frame, lowercased (headers are case-insensitive).
const CONTENT_LENGTH: &[u8] = b"content-length:";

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
    /// After a frame whose body length is unknown or refused: skip to the next `Content-Length:`.
    skip_to_next_frame: bool,
}

impl<R: BufRead> Framed<R> {
    pub fn new(inner: R) -> Framed<R> {
        Framed {
            inner,
            pending: Vec::new(),
            position: 0,
            skip_to_next_frame: false,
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

/// Discards input up to the next `Content-Length:` (left to be read); `Ok(false)` at the end of the input.
/// The header name has one `c`, at its start, so a mismatch restarts the match at this byte or before it.
fn skip_to_next_frame<R: BufRead>(input: &mut Framed<R>) -> io::Result<bool> {
    let mut matched = 0;
    loop {
        let available = input.fill_buf()?;
        if available.is_empty() {
            return Ok(false);
        }
        let mut found_at = None;
        for (idx, byte) in available.iter().enumerate() {
            let byte = byte.to_ascii_lowercase();
            if byte == CONTENT_LENGTH[matched] {
                matched += 1;
                if matched == CONTENT_LENGTH.len() {
                    found_at = Some(idx + 1);
                    break;
                }
            } else {
                matched = usize::from(byte == CONTENT_LENGTH[0]);
            }
        }
        match found_at {
            Some(end) => {
                input.consume(end);
                input.push_back(b"Content-Length:");
                return Ok(true);
            }
            None => {
                let n = available.len();
                input.consume(n);
            }
        }
    }
}

/// Where the next frame's header starts inside a body that is shorter than its length: the first
/// `Content-Length:` at or after `from` whose preceding bytes are a complete JSON value.
fn next_frame_inside(body: &[u8], from: usize) -> Option<usize> {
    let mut start = from.saturating_sub(CONTENT_LENGTH.len() - 1);
    loop {
        let found = body
            .get(start..)?
            .windows(CONTENT_LENGTH.len())
            .position(|window| window.eq_ignore_ascii_case(CONTENT_LENGTH))?;
        let at = start + found;
        if serde_json::from_slice::<serde::de::IgnoredAny>(&body[..at]).is_ok() {
            return Some(at);
        }
        start = at + 1;
    }
}

/// Reads the next frame; `Ok(None)` at the end of the input.
pub fn read<R: BufRead>(input: &mut Framed<R>) -> io::Result<Option<Incoming>> {
    if input.skip_to_next_frame {
        input.skip_to_next_frame = false;
        if !skip_to_next_frame(input)? {
            return Ok(None);
        }
    }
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
            input.skip_to_next_frame = true;
            return Ok(Some(malformed(
                Value::Null,
                PARSE_ERROR,
                "message without a Content-Length header",
            )));
        }
        Some(Err(reason)) => {
            input.skip_to_next_frame = true;
            return Ok(Some(malformed(Value::Null, PARSE_ERROR, reason)));
        }
        Some(Ok(length)) => length,
    };
    if length > MAX_MESSAGE_BYTES {
        input.skip_to_next_frame = true;
        return Ok(Some(malformed(
            Value::Null,
            PARSE_ERROR,
            format!(
                "message of {length} bytes exceeds the limit of {MAX_MESSAGE_BYTES}; skipped to the next message"
            ),
        )));
    }
    // The body as it arrives: a length larger than what the client sent is found out when the next
    // frame's header shows up inside it, without waiting for the rest.
    let mut body: Vec<u8> = Vec::with_capacity(length.min(64 * 1024));
    while body.len() < length {
        let available = input.fill_buf()?;
        if available.is_empty() {
            return Ok(Some(malformed(
                Value::Null,
                PARSE_ERROR,
                format!(
                    "the input ended inside a message ({} of its {length} bytes)",
                    body.len()
                ),
            )));
        }
        let n = available.len().min(length - body.len());
        let searched = body.len();
        body.extend_from_slice(&available[..n]);
        input.consume(n);
        if let Some(at) = next_frame_inside(&body, searched) {
            input.push_back(&body[at..]);
            return Ok(Some(malformed(
                Value::Null,
                PARSE_ERROR,
                format!(
                    "message shorter than its Content-Length of {length} (the next message started after {at} bytes)"
                ),
            )));
        }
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
    fn an_oversized_length_is_refused_at_once_and_the_next_frame_is_read() -> Result<(), String> {
        let huge = format!(
            "Content-Length: {}\r\n\r\n{{\"jsonrpc\":\"2.0\",\"id\":1,\"method\":\"hover\"}}",
            MAX_MESSAGE_BYTES + 1
        );
        let input = [
            huge,
            frame(r#"{"jsonrpc":"2.0","id":2,"method":"shutdown"}"#),
            frame(r#"{"jsonrpc":"2.0","method":"exit"}"#),
        ]
        .concat();
        assert_eq!(
            kinds(&read_all(&input)?),
            ["malformed", "request shutdown", "notification exit"]
        );
        // Without any later frame: the refusal, then the end of the input.
        let alone = format!("Content-Length: {}\r\n\r\n", usize::MAX);
        assert_eq!(kinds(&read_all(&alone)?), ["malformed"]);
        Ok(())
    }

    #[test]
    fn input_that_ends_inside_a_body_is_reported() -> Result<(), String> {
        let frames = read_all("Content-Length: 50\r\n\r\n{\"id\":1")?;
        let [Incoming::Malformed { reason, .. }] = frames.as_slice() else {
            return Err(format!("{frames:?}"));
        };
        assert!(reason.contains("7 of its 50 bytes"), "{reason}");
        Ok(())
    }

    /// A stream that fails when read past its bytes, as a client that waits for an answer blocks.
    struct WaitingClient {
        bytes: Vec<u8>,
        position: usize,
    }

    impl Read for WaitingClient {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
            let rest = &self.bytes[self.position..];
            if rest.is_empty() {
                return Err(io::Error::new(
                    io::ErrorKind::WouldBlock,
                    "read past what the client sent",
                ));
            }
            // A few bytes at a time, as a pipe may deliver them.
            let n = rest.len().min(buf.len()).min(7);
            buf[..n].copy_from_slice(&rest[..n]);
            self.position += n;
            Ok(n)
        }
    }

    #[test]
    fn a_short_body_is_answered_without_waiting_for_the_bytes_it_claims() -> Result<(), String> {
        let body = r#"{"jsonrpc":"2.0","id":1,"method":"hover"}"#;
        let next = frame(r#"{"jsonrpc":"2.0","id":2,"method":"shutdown"}"#);
        let client = WaitingClient {
            bytes: format!("Content-Length: 100000\r\n\r\n{body}\r\n{next}").into_bytes(),
            position: 0,
        };
        let mut reader = Framed::new(io::BufReader::with_capacity(16, client));
        let first = read(&mut reader).map_err(|error| error.to_string())?;
        assert!(
            matches!(&first, Some(Incoming::Malformed { reason, .. }) if reason.contains("shorter")),
            "{first:?}"
        );
        let second = read(&mut reader).map_err(|error| error.to_string())?;
        assert!(
            matches!(&second, Some(Incoming::Request(request)) if request.method == "shutdown"),
            "{second:?}"
        );
        // Only now does the reader wait for more.
        assert!(read(&mut reader).is_err());
        Ok(())
    }
}
