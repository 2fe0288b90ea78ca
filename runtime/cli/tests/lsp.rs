//! Language-server sessions against the built binary: `coco lsp` is spawned, and the test speaks the
//! protocol to it over stdin/stdout with `Content-Length` framing, as an editor does.
//!
//! One session walks the life of an editor's connection (initialize, open a file with an error, hover,
//! definition, completion, outline, change, shutdown, exit) and checks every reply; another feeds the
//! server bad input of every kind and checks that each gets its error and that the server still answers
//! afterwards. A reader thread parses the server's frames and hands them over a channel, so a server that
//! stops answering fails the test after a timeout instead of hanging it.

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::Duration;

const TIMEOUT: Duration = Duration::from_secs(20);

/// The file the main session opens. Line 5 has an unknown predicate after a quoted atom with a two-byte
/// and a four-byte character, so its column differs in bytes (36), characters (32) and UTF-16 units (33).
const SOURCE: &str = "%! A cell is safe when no hazard covers it.
safe(X) :- cell(X), \\+ hazard(X).
cell(a).
cell(b).
0.2::hazard(b).
risky(X) :- cell(X), X \\= 'é😀', nope(X).
doubt_feature(controller, {tuning_0, tuning_1}).
query(safe(a)).
query(risky(b)).
near(X) :- cell(X), distance(X, water) < 2.0.
query(near(a)).
";

const URI: &str = "file:///tmp/coco-lsp-test/session.coco";

struct Session {
    child: Child,
    stdin: Option<ChildStdin>,
    frames: Receiver<Value>,
    /// Notifications received while waiting for a response.
    notifications: Vec<Value>,
}

/// The cache directory the server under test writes the stdlib to.
fn cache_home() -> std::path::PathBuf {
    std::env::temp_dir().join(format!("coco-lsp-cache-{}", std::process::id()))
}

impl Session {
    fn start() -> Result<Session, String> {
        let mut child = Command::new(env!("CARGO_BIN_EXE_coco"))
            .arg("lsp")
            // Go to definition writes the stdlib to the cache directory: a temporary one, not the user's.
            .env("XDG_CACHE_HOME", cache_home())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|error| format!("cannot start coco lsp: {error}"))?;
        let stdout = child.stdout.take().ok_or("no stdout")?;
        let stdin = child.stdin.take();
        let (sender, frames) = mpsc::channel();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(stdout);
            while let Some(frame) = read_frame(&mut reader) {
                if sender.send(frame).is_err() {
                    break;
                }
            }
        });
        Ok(Session {
            child,
            stdin,
            frames,
            notifications: Vec::new(),
        })
    }

    fn send_raw(&mut self, bytes: &[u8]) -> Result<(), String> {
        let stdin = self.stdin.as_mut().ok_or("stdin closed")?;
        stdin
            .write_all(bytes)
            .and_then(|()| stdin.flush())
            .map_err(|error| format!("cannot write to the server: {error}"))
    }

    fn send(&mut self, message: &Value) -> Result<(), String> {
        let body = message.to_string();
        self.send_raw(format!("Content-Length: {}\r\n\r\n{body}", body.len()).as_bytes())
    }

    fn notify(&mut self, method: &str, params: Value) -> Result<(), String> {
        self.send(&json!({ "jsonrpc": "2.0", "method": method, "params": params }))
    }

    /// Sends a request and returns the whole response (with `result` or `error`).
    fn request(&mut self, id: i64, method: &str, params: Value) -> Result<Value, String> {
        self.send(&json!({ "jsonrpc": "2.0", "id": id, "method": method, "params": params }))?;
        self.response(&json!(id))
    }

    /// Waits for the response with the given id, keeping the notifications that come before it.
    fn response(&mut self, id: &Value) -> Result<Value, String> {
        loop {
            let frame = self.next_frame()?;
            if frame.get("method").is_some() {
                self.notifications.push(frame);
            } else if frame.get("id") == Some(id) {
                return Ok(frame);
            }
        }
    }

    /// Waits for the next notification of a method (one received earlier counts).
    fn notification(&mut self, method: &str) -> Result<Value, String> {
        if let Some(idx) = self
            .notifications
            .iter()
            .position(|frame| frame["method"] == method)
        {
            return Ok(self.notifications.remove(idx));
        }
        loop {
            let frame = self.next_frame()?;
            if frame["method"] == method {
                return Ok(frame);
            }
        }
    }

    fn next_frame(&mut self) -> Result<Value, String> {
        self.frames
            .recv_timeout(TIMEOUT)
            .map_err(|_| "the server sent nothing in time (or exited)".to_string())
    }

    /// Waits for the server to exit and returns its exit code.
    fn exit_code(mut self) -> Result<i32, String> {
        self.stdin = None;
        for _ in 0..200 {
            if let Some(status) = self.child.try_wait().map_err(|error| error.to_string())? {
                return status
                    .code()
                    .ok_or_else(|| "killed by a signal".to_string());
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.child.kill();
        Err("the server did not exit".to_string())
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
    }
}

/// Reads one `Content-Length` frame and parses its body; `None` at the end of the stream.
fn read_frame(reader: &mut impl BufRead) -> Option<Value> {
    let mut length = None;
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(value) = line.strip_prefix("Content-Length: ") {
            length = value.parse::<usize>().ok();
        }
    }
    let mut body = vec![0; length?];
    reader.read_exact(&mut body).ok()?;
    serde_json::from_slice(&body).ok()
}

fn position(line: u32, character: u32) -> Value {
    json!({ "textDocument": { "uri": URI }, "position": { "line": line, "character": character } })
}

fn range(value: &Value) -> [u64; 4] {
    let get = |end: &str, part: &str| value[end][part].as_u64().unwrap_or(u64::MAX);
    [
        get("start", "line"),
        get("start", "character"),
        get("end", "line"),
        get("end", "character"),
    ]
}

fn initialize(session: &mut Session) -> Result<Value, String> {
    let reply = session.request(
        1,
        "initialize",
        json!({ "processId": null, "rootUri": null, "capabilities": {} }),
    )?;
    session.notify("initialized", json!({}))?;
    Ok(reply)
}

#[test]
fn an_editor_session() -> Result<(), String> {
    let mut session = Session::start()?;
    let reply = initialize(&mut session)?;
    let capabilities = &reply["result"]["capabilities"];
    assert_eq!(capabilities["textDocumentSync"], json!(1), "{reply}");
    assert_eq!(capabilities["hoverProvider"], json!(true), "{reply}");
    assert_eq!(capabilities["definitionProvider"], json!(true), "{reply}");
    assert_eq!(
        capabilities["documentSymbolProvider"],
        json!(true),
        "{reply}"
    );
    assert!(capabilities["completionProvider"].is_object(), "{reply}");
    assert_eq!(reply["result"]["serverInfo"]["name"], "coco");

    session.notify(
        "textDocument/didOpen",
        json!({ "textDocument": { "uri": URI, "languageId": "coco", "version": 1, "text": SOURCE } }),
    )?;
    let published = session.notification("textDocument/publishDiagnostics")?;
    let params = &published["params"];
    assert_eq!(params["uri"], URI);
    assert_eq!(params["version"], 1);
    let diagnostics = params["diagnostics"].as_array().ok_or("no diagnostics")?;
    assert_eq!(diagnostics.len(), 1, "{published}");
    let diagnostic = &diagnostics[0];
    assert_eq!(diagnostic["code"], "E0101");
    assert_eq!(diagnostic["severity"], 1);
    assert_eq!(diagnostic["source"], "coco");
    let message = diagnostic["message"].as_str().unwrap_or("");
    assert!(message.contains("unknown predicate `nope/1`"), "{message}");
    // UTF-16 columns: `'é😀'` is 4 units before `nope`, not 3 characters or 7 bytes.
    assert_eq!(range(&diagnostic["range"]), [5, 33, 5, 37]);

    // Hover on a use of `safe` (in the query) shows its doc comment and its clause.
    let hover = session.request(2, "textDocument/hover", position(7, 7))?;
    let contents = hover["result"]["contents"]["value"].as_str().unwrap_or("");
    assert!(
        contents.contains("A cell is safe when no hazard covers it."),
        "{hover}"
    );
    assert!(
        contents.contains("safe(X) :- cell(X), \\+ hazard(X)."),
        "{hover}"
    );
    assert_eq!(hover["result"]["contents"]["kind"], "markdown");
    assert_eq!(range(&hover["result"]["range"]), [7, 6, 7, 10]);

    // Hover on a builtin shows its signature and its stdlib doc.
    let hover = session.request(3, "textDocument/hover", position(9, 22))?;
    let contents = hover["result"]["contents"]["value"].as_str().unwrap_or("");
    assert!(contents.contains("distance(location, tag)"), "{hover}");
    assert!(contents.contains("Euclidean distance"), "{hover}");

    // Hover where there is no symbol: null.
    let hover = session.request(4, "textDocument/hover", position(0, 3))?;
    assert_eq!(hover["result"], Value::Null, "{hover}");

    // Definition of `cell` (used in the first rule) is the head of its first clause.
    let definition = session.request(5, "textDocument/definition", position(1, 12))?;
    assert_eq!(definition["result"]["uri"], URI, "{definition}");
    assert_eq!(range(&definition["result"]["range"]), [2, 0, 2, 4]);

    // Definition of a stdlib builtin: its declaration in the embedded stdlib, written to the cache
    // directory (not a path of the machine the binary was built on).
    let definition = session.request(6, "textDocument/definition", position(9, 22))?;
    let target = definition["result"]["uri"].as_str().unwrap_or("");
    let cached = cache_home().join(concat!(
        "coco/stdlib-",
        env!("CARGO_PKG_VERSION"),
        "/spatial.coco"
    ));
    let cached = cached.canonicalize().map_err(|error| error.to_string())?;
    assert_eq!(
        target,
        format!("file://{}", cached.display()),
        "{definition}"
    );
    assert_eq!(range(&definition["result"]["range"])[1], 11, "{definition}");

    let completion = session.request(7, "textDocument/completion", position(9, 11))?;
    let items = completion["result"]
        .as_array()
        .ok_or("no completion items")?;
    let item = |label: &str| items.iter().find(|item| item["label"] == label).cloned();
    let over = item("over").ok_or("no `over` in the completion")?;
    assert_eq!(over["labelDetails"]["detail"], "/2");
    assert!(over["detail"]
        .as_str()
        .is_some_and(|detail| detail.contains("over(location, tag)")));
    let safe = item("safe").ok_or("no `safe` in the completion")?;
    assert_eq!(safe["labelDetails"]["detail"], "/1");
    assert!(item("query").is_some() && item("member").is_some());

    let outline = session.request(
        8,
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": URI } }),
    )?;
    let names: Vec<&str> = outline["result"]
        .as_array()
        .ok_or("no outline")?
        .iter()
        .filter_map(|symbol| symbol["name"].as_str())
        .collect();
    assert_eq!(
        names,
        [
            "safe/1",
            "cell/1",
            "hazard/1",
            "risky/1",
            "controller",
            "query(safe(a))",
            "query(risky(b))",
            "near/1",
            "query(near(a))",
        ]
    );

    // Fixing the error clears the diagnostics.
    let fixed = SOURCE.replace("nope(X)", "hazard(X)");
    session.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": URI, "version": 2 }, "contentChanges": [{ "text": fixed }] }),
    )?;
    let published = session.notification("textDocument/publishDiagnostics")?;
    assert_eq!(published["params"]["version"], 2);
    assert_eq!(published["params"]["diagnostics"], json!([]), "{published}");

    let shutdown = session.request(9, "shutdown", Value::Null)?;
    assert_eq!(shutdown["result"], Value::Null);
    assert!(shutdown.get("error").is_none(), "{shutdown}");
    session.notify("exit", Value::Null)?;
    assert_eq!(session.exit_code()?, 0);
    Ok(())
}

#[test]
fn bad_input_gets_errors_and_the_server_goes_on() -> Result<(), String> {
    let mut session = Session::start()?;

    // Before `initialize`.
    let early = session.request(1, "textDocument/hover", position(0, 0))?;
    assert_eq!(early["error"]["code"], -32002, "{early}");
    initialize(&mut session)?;

    // Not JSON, not an object, no length: parse errors and invalid requests with a null id.
    session.send_raw(b"Content-Length: 9\r\n\r\n{garbage!")?;
    assert_eq!(session.response(&Value::Null)?["error"]["code"], -32700);
    session.send_raw(b"Content-Length: 6\r\n\r\n[1, 2]")?;
    assert_eq!(session.response(&Value::Null)?["error"]["code"], -32600);
    session.send_raw(b"Content-Type: nothing\r\n\r\n")?;
    assert_eq!(session.response(&Value::Null)?["error"]["code"], -32700);

    // A request id that is not an integer or string is echoed back with the error.
    session.send(&json!({ "jsonrpc": "2.0", "id": 2.5, "method": "shutdown" }))?;
    assert_eq!(session.response(&json!(2.5))?["error"]["code"], -32600);

    // Parameters of the wrong shape, and an unknown method.
    let bad = session.request(3, "textDocument/hover", json!({ "position": "here" }))?;
    assert_eq!(bad["error"]["code"], -32602, "{bad}");
    let bad = session.request(4, "textDocument/definition", json!([1, 2, 3]))?;
    assert_eq!(bad["error"]["code"], -32602, "{bad}");
    let unknown = session.request(5, "textDocument/frobnicate", json!({}))?;
    assert_eq!(unknown["error"]["code"], -32601, "{unknown}");

    // Notifications with bad parameters are dropped; a change of an unopened file is ignored.
    session.notify("textDocument/didOpen", json!({ "textDocument": 42 }))?;
    session.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": "file:///nowhere.coco", "version": 1 }, "contentChanges": [] }),
    )?;

    // Requests about a file that is not open, and positions far outside the file, answer null.
    let hover = session.request(6, "textDocument/hover", position(0, 0))?;
    assert_eq!(hover["result"], Value::Null, "{hover}");
    session.notify(
        "textDocument/didOpen",
        json!({ "textDocument": { "uri": URI, "languageId": "coco", "version": 1, "text": "a :- b(.\n" } }),
    )?;
    let published = session.notification("textDocument/publishDiagnostics")?;
    assert!(
        published["params"]["diagnostics"]
            .as_array()
            .is_some_and(|list| !list.is_empty()),
        "{published}"
    );
    let far = session.request(
        7,
        "textDocument/hover",
        position(4_000_000_000, 4_000_000_000),
    )?;
    assert_eq!(far["result"], Value::Null, "{far}");
    let outline = session.request(
        8,
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": URI } }),
    )?;
    assert!(outline["result"].is_array(), "{outline}");

    // Still alive: a second `initialize` is refused, then shutdown refuses further requests.
    let again = session.request(9, "initialize", json!({ "capabilities": {} }))?;
    assert_eq!(again["error"]["code"], -32600, "{again}");
    session.request(10, "shutdown", Value::Null)?;
    let late = session.request(11, "textDocument/hover", position(0, 0))?;
    assert_eq!(late["error"]["code"], -32600, "{late}");
    session.notify("exit", Value::Null)?;
    assert_eq!(session.exit_code()?, 0);
    Ok(())
}

#[test]
fn exit_without_shutdown_or_a_closed_pipe_exits_1() -> Result<(), String> {
    let mut session = Session::start()?;
    initialize(&mut session)?;
    session.notify("exit", Value::Null)?;
    assert_eq!(session.exit_code()?, 1);

    let mut session = Session::start()?;
    initialize(&mut session)?;
    assert_eq!(session.exit_code()?, 1);
    Ok(())
}
