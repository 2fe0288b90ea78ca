//! The language server (`coco lsp`): diagnostics, hover, go to definition, completion, find references,
//! rename and the document outline for constitution files, over the Language Server Protocol on
//! stdin/stdout.
//!
//! The server is synchronous and single-threaded: it reads one message (`transport`), answers it, and
//! reads the next. Every open document is kept analysed (`document`: parsed, checked, its symbol table
//! built) and re-analysed from scratch on each change, after which its diagnostics are published; the
//! requests are answered from that analysis (`features`, `references`), and from the language's own words
//! (`language_words`: distributions, `~`, `::`, the directives, snippets). Go to definition of a builtin
//! opens the embedded stdlib, written to the user's cache directory, and completion offers the tags of the
//! map a workspace's `coco.toml` names (`workspace`). The stdlib's builtin table is parsed once at
//! start-up and shared by all documents. Positions are UTF-16 code units on the wire and byte offsets
//! inside (`position`). The server only parses and checks: it never grounds or compiles, so it needs no
//! memory budget of its own (the front end bounds nesting depth and diagnostics per file).
//!
//! The server survives every input. A frame that is not a message gets a JSON-RPC error response and the
//! next frame is read; a request with parameters of the wrong shape gets `InvalidParams`, an unknown
//! method `MethodNotFound`, a request before `initialize` `ServerNotInitialized`, a request after
//! `shutdown` `InvalidRequest`. A notification that cannot be used is logged on stderr and dropped (a
//! notification has no answer). As a last line of defence, a panic while answering a message (a bug) is
//! caught and answered with `InternalError`, so one bad request does not end the session. The session ends
//! at `exit` (status 0 after `shutdown`, 1 without, as the protocol says) or at the end of the input (1).

mod document;
mod features;
mod language_words;
mod position;
mod references;
mod transport;
mod workspace;

use document::Document;
use lsp_server::{ErrorCode, Message, Notification, Request, Response, ResponseError};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Notification as _,
    PublishDiagnostics,
};
use lsp_types::request::{
    Completion, DocumentSymbolRequest, GotoDefinition, HoverRequest, PrepareRenameRequest,
    References, Rename, Request as _,
};
use lsp_types::{
    CompletionOptions, CompletionResponse, DocumentSymbolResponse, GotoDefinitionResponse,
    HoverProviderCapability, InitializeResult, OneOf, PositionEncodingKind, PrepareRenameResponse,
    PublishDiagnosticsParams, RenameOptions, ServerCapabilities, ServerInfo,
    TextDocumentSyncCapability, TextDocumentSyncKind, Uri,
};
use serde::de::DeserializeOwned;
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::{self, BufRead, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// How a session ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SessionEnd {
    /// `exit` after `shutdown`.
    Clean,
    /// `exit` without `shutdown`, or the input ended.
    Unclean,
}

/// What the server reads and writes outside the protocol.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ServerConfig {
    /// Where go to definition writes the embedded stdlib files (`None`: builtins have no definition).
    pub stdlib_dir: Option<PathBuf>,
}

impl ServerConfig {
    /// The stdlib in the user's cache directory (`$XDG_CACHE_HOME/coco/stdlib-VERSION`).
    pub fn from_environment() -> ServerConfig {
        ServerConfig {
            stdlib_dir: workspace::default_stdlib_dir(),
        }
    }
}

/// Serves the protocol on stdin/stdout until the client says `exit` or closes stdin.
pub fn serve_stdio() -> io::Result<SessionEnd> {
    let stdin = io::stdin();
    let stdout = io::stdout();
    serve(stdin.lock(), stdout.lock())
}

/// Serves the protocol on any pair of streams, with the stdlib in the user's cache directory.
pub fn serve(input: impl BufRead, output: impl Write) -> io::Result<SessionEnd> {
    serve_with(&ServerConfig::from_environment(), input, output)
}

/// Serves the protocol on any pair of streams (the tests use in-memory ones).
pub fn serve_with(
    config: &ServerConfig,
    input: impl BufRead,
    mut output: impl Write,
) -> io::Result<SessionEnd> {
    let mut input = transport::Framed::new(input);
    let mut server = Server {
        documents: BTreeMap::new(),
        state: State::Uninitialized,
        config: config.clone(),
        map_tags: workspace::MapTags::default(),
        files: document::FileCache::default(),
    };
    while let Some(incoming) = transport::read(&mut input)? {
        match incoming {
            transport::Incoming::Request(request) => {
                let id = request.id.clone();
                let response = catch_unwind(AssertUnwindSafe(|| server.request(request)))
                    .unwrap_or_else(|_| {
                        Err(error(
                            ErrorCode::InternalError,
                            "internal error of the language server, please report it",
                        ))
                    });
                let response = Response {
                    id,
                    response_result: response,
                };
                transport::write(&mut output, Message::Response(response))?;
            }
            transport::Incoming::Notification(notification) => {
                if notification.method == "exit" {
                    return Ok(match server.state {
                        State::ShutDown => SessionEnd::Clean,
                        _ => SessionEnd::Unclean,
                    });
                }
                let method = notification.method.clone();
                let outgoing = catch_unwind(AssertUnwindSafe(|| server.notification(notification)))
                    .unwrap_or_else(|_| {
                        log(&format!("internal error while handling `{method}`"));
                        Vec::new()
                    });
                for message in outgoing {
                    transport::write(&mut output, Message::Notification(message))?;
                }
            }
            transport::Incoming::Response => {}
            transport::Incoming::Malformed { id, code, reason } => {
                log(&reason);
                transport::write_error(&mut output, id, code, &reason)?;
            }
        }
    }
    Ok(SessionEnd::Unclean)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    Uninitialized,
    Running,
    ShutDown,
}

struct Server {
    /// Open documents by URI.
    documents: BTreeMap<Uri, Document>,
    state: State,
    config: ServerConfig,
    /// The tags of the maps named by the workspaces' `coco.toml` files.
    map_tags: workspace::MapTags,
    /// The consulted and CSV files of the open documents, read again only when they change on disk.
    files: document::FileCache,
}

fn error(code: ErrorCode, message: impl Into<String>) -> ResponseError {
    ResponseError {
        code: code as i32,
        message: message.into(),
        data: None,
    }
}

fn log(message: &str) {
    eprintln!("coco lsp: {message}");
}

/// The parameters of a message, or an `InvalidParams` error saying what is wrong with them.
fn params<P: DeserializeOwned>(method: &str, params: Value) -> Result<P, ResponseError> {
    serde_json::from_value(params).map_err(|problem| {
        error(
            ErrorCode::InvalidParams,
            format!("invalid parameters for `{method}`: {problem}"),
        )
    })
}

fn to_value(result: impl serde::Serialize) -> Result<Value, ResponseError> {
    serde_json::to_value(result)
        .map_err(|problem| error(ErrorCode::InternalError, problem.to_string()))
}

impl Server {
    fn request(&mut self, request: Request) -> Result<Value, ResponseError> {
        let Request {
            method,
            params: raw,
            ..
        } = request;
        match (self.state, method.as_str()) {
            (State::Uninitialized, "initialize") => {
                self.state = State::Running;
                to_value(initialize_result())
            }
            (State::Uninitialized, _) => Err(error(
                ErrorCode::ServerNotInitialized,
                format!("`{method}` before `initialize`"),
            )),
            (State::ShutDown, _) => Err(error(
                ErrorCode::InvalidRequest,
                format!("`{method}` after `shutdown`"),
            )),
            (State::Running, "initialize") => Err(error(
                ErrorCode::InvalidRequest,
                "`initialize` was already sent",
            )),
            (State::Running, "shutdown") => {
                self.state = State::ShutDown;
                Ok(Value::Null)
            }
            (State::Running, HoverRequest::METHOD) => {
                let hover_params: lsp_types::HoverParams = params(&method, raw)?;
                let at = hover_params.text_document_position_params;
                let hover = self
                    .documents
                    .get(&at.text_document.uri)
                    .and_then(|document| {
                        features::hover(document, at.position)
                            .or_else(|| language_words::word_hover(document, at.position))
                    });
                to_value(hover)
            }
            (State::Running, GotoDefinition::METHOD) => {
                let definition_params: lsp_types::GotoDefinitionParams = params(&method, raw)?;
                let at = definition_params.text_document_position_params;
                let stdlib_dir = self.config.stdlib_dir.as_deref();
                let location = self
                    .documents
                    .get(&at.text_document.uri)
                    .and_then(|document| features::definition(document, at.position, stdlib_dir));
                to_value(location.map(GotoDefinitionResponse::Scalar))
            }
            (State::Running, Completion::METHOD) => {
                let completion_params: lsp_types::CompletionParams = params(&method, raw)?;
                let at = completion_params.text_document_position;
                let tags = features::document_folder(&at.text_document.uri)
                    .map(|folder| self.map_tags.for_folder(&folder, &log))
                    .unwrap_or_default();
                let items = self
                    .documents
                    .get(&at.text_document.uri)
                    .map(|document| features::completion_at(document, at.position, &tags));
                to_value(items.map(CompletionResponse::Array))
            }
            (State::Running, DocumentSymbolRequest::METHOD) => {
                let symbol_params: lsp_types::DocumentSymbolParams = params(&method, raw)?;
                let outline = self
                    .documents
                    .get(&symbol_params.text_document.uri)
                    .map(features::document_symbols);
                to_value(outline.map(DocumentSymbolResponse::Nested))
            }
            (State::Running, References::METHOD) => {
                let reference_params: lsp_types::ReferenceParams = params(&method, raw)?;
                let at = reference_params.text_document_position;
                let include = reference_params.context.include_declaration;
                let locations = self
                    .documents
                    .get(&at.text_document.uri)
                    .and_then(|document| references::references(document, at.position, include));
                to_value(locations)
            }
            (State::Running, PrepareRenameRequest::METHOD) => {
                let at: lsp_types::TextDocumentPositionParams = params(&method, raw)?;
                let range = self
                    .documents
                    .get(&at.text_document.uri)
                    .and_then(|document| references::prepare_rename(document, at.position));
                to_value(range.map(PrepareRenameResponse::Range))
            }
            (State::Running, Rename::METHOD) => {
                let rename_params: lsp_types::RenameParams = params(&method, raw)?;
                let at = rename_params.text_document_position;
                let document = self.documents.get(&at.text_document.uri).ok_or_else(|| {
                    error(
                        ErrorCode::InvalidParams,
                        "rename in a document that is not open",
                    )
                })?;
                let edit = references::rename(document, at.position, &rename_params.new_name)
                    .map_err(|reason| error(ErrorCode::InvalidRequest, reason))?;
                to_value(edit)
            }
            (State::Running, _) => Err(error(
                ErrorCode::MethodNotFound,
                format!("unknown method `{method}`"),
            )),
        }
    }

    /// Handles a notification; returns the notifications to send (published diagnostics).
    fn notification(&mut self, notification: Notification) -> Vec<Notification> {
        let Notification {
            method,
            params: raw,
        } = notification;
        if self.state != State::Running {
            return Vec::new();
        }
        let result = match method.as_str() {
            DidOpenTextDocument::METHOD => {
                params::<lsp_types::DidOpenTextDocumentParams>(&method, raw).map(|open| {
                    let item = open.text_document;
                    self.update(item.uri, item.version, item.text)
                })
            }
            DidChangeTextDocument::METHOD => {
                params::<lsp_types::DidChangeTextDocumentParams>(&method, raw).map(|change| {
                    let uri = change.text_document.uri;
                    let Some(document) = self.documents.get(&uri) else {
                        log(&format!(
                            "change of a document that is not open: {}",
                            uri.as_str()
                        ));
                        return Vec::new();
                    };
                    let text = document.changed_text(change.content_changes);
                    self.update(uri, change.text_document.version, text)
                })
            }
            DidCloseTextDocument::METHOD => {
                params::<lsp_types::DidCloseTextDocumentParams>(&method, raw).map(|close| {
                    let uri = close.text_document.uri;
                    self.documents.remove(&uri);
                    // Clear the problems of the closed file in the client.
                    vec![publish(uri, Vec::new(), None)]
                })
            }
            _ => Ok(Vec::new()),
        };
        result.unwrap_or_else(|problem| {
            log(&problem.message);
            Vec::new()
        })
    }

    /// Analyses a document's new text, stores it, and returns its diagnostics to publish.
    fn update(&mut self, uri: Uri, version: i32, text: String) -> Vec<Notification> {
        let document = Document::analyse_with(uri.clone(), text, &mut self.files);
        let diagnostics = document.lsp_diagnostics();
        self.documents.insert(uri.clone(), document);
        vec![publish(uri, diagnostics, Some(version))]
    }
}

fn publish(
    uri: Uri,
    diagnostics: Vec<lsp_types::Diagnostic>,
    version: Option<i32>,
) -> Notification {
    let publish_params = PublishDiagnosticsParams {
        uri,
        diagnostics,
        version,
    };
    Notification {
        method: PublishDiagnostics::METHOD.to_string(),
        params: serde_json::to_value(publish_params).unwrap_or(Value::Null),
    }
}

fn initialize_result() -> InitializeResult {
    InitializeResult {
        capabilities: ServerCapabilities {
            position_encoding: Some(PositionEncodingKind::UTF16),
            text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
            hover_provider: Some(HoverProviderCapability::Simple(true)),
            definition_provider: Some(OneOf::Left(true)),
            completion_provider: Some(CompletionOptions {
                trigger_characters: Some(vec!["~".to_string()]),
                ..CompletionOptions::default()
            }),
            document_symbol_provider: Some(OneOf::Left(true)),
            references_provider: Some(OneOf::Left(true)),
            rename_provider: Some(OneOf::Right(RenameOptions {
                prepare_provider: Some(true),
                work_done_progress_options: lsp_types::WorkDoneProgressOptions::default(),
            })),
            ..ServerCapabilities::default()
        },
        server_info: Some(ServerInfo {
            name: "coco".to_string(),
            version: Some(env!("CARGO_PKG_VERSION").to_string()),
        }),
    }
}
