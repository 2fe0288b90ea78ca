#!/usr/bin/env node
// Loads the extension from an unpacked .vsix the way VS Code would, in plain node: `require('vscode')` is
// answered by a stub module (the few classes vscode-languageclient constructs, and namespaces whose
// functions return disposables), then `extension.js` is required from the package (so a dependency left
// out of the package fails here, as it would in VS Code), `activate` runs with `coco.server.path` set to
// SERVER, and `deactivate` stops the client. Prints one JSON object: the exports it found, the error
// messages the extension showed, and whether the language client reached the running state (it has
// then started `SERVER lsp` and finished the LSP initialize handshake with it).
// runtime/cli/tests/vscode_package.rs packages the extension with vsce, unpacks it and runs this.
//
// Usage: node load-vsix.js UNPACKED_DIR SERVER

'use strict';

const Module = require('module');
const path = require('path');

const [unpacked, server] = process.argv.slice(2);
if (!unpacked || !server) {
  console.error('usage: node load-vsix.js UNPACKED_DIR SERVER');
  process.exit(2);
}

const shownErrors = [];
const outputLines = [];

class Disposable {
  constructor(callOnDispose) {
    this.callOnDispose = callOnDispose;
  }
  static from(...disposables) {
    return new Disposable(() => disposables.forEach((d) => d && d.dispose && d.dispose()));
  }
  dispose() {
    if (typeof this.callOnDispose === 'function') {
      this.callOnDispose();
    }
  }
}

class EventEmitter {
  constructor() {
    this.listeners = [];
    this.event = (listener) => {
      this.listeners.push(listener);
      return new Disposable(() => {
        this.listeners = this.listeners.filter((l) => l !== listener);
      });
    };
  }
  fire(value) {
    this.listeners.forEach((listener) => listener(value));
  }
  dispose() {
    this.listeners = [];
  }
}

class CancellationTokenSource {
  constructor() {
    const emitter = new EventEmitter();
    this.token = { isCancellationRequested: false, onCancellationRequested: emitter.event };
    this.emitter = emitter;
  }
  cancel() {
    this.token.isCancellationRequested = true;
    this.emitter.fire();
  }
  dispose() {}
}

class CancellationError extends Error {}
class Diagnostic {}
class CodeAction {}

// Any other property of a namespace is a function returning a disposable (an `on...` event subscription
// or a provider registration) or, when capitalised, an empty class; that is enough for the client to
// start, since it only constructs a few values and registers providers and listeners.
const noOpEvent = () => new Disposable();
function namespace(members) {
  return new Proxy(members, {
    get(target, name) {
      if (name in target) {
        return target[name];
      }
      if (typeof name === 'string' && name.startsWith('on')) {
        return noOpEvent;
      }
      if (typeof name === 'string' && /^[A-Z]/.test(name)) {
        // A class or an enum: constructible and extensible, every static member a number.
        target[name] = new Proxy(class {}, {
          get: (cls, member) => (member in cls ? cls[member] : 0),
        });
        return target[name];
      }
      return () => new Disposable();
    },
  });
}

const outputChannel = namespace({
  appendLine: (line) => outputLines.push(String(line)),
  append: (text) => outputLines.push(String(text)),
  replace: () => {},
  clear: () => {},
  show: () => {},
  hide: () => {},
  dispose: () => {},
  name: 'CoCo language server',
});

const configuration = { get: (key) => (key === 'server.path' ? server : undefined), has: () => false };

const vscodeStub = namespace({
  Disposable,
  EventEmitter,
  CancellationTokenSource,
  CancellationError,
  Diagnostic,
  CodeAction,
  version: '1.82.0',
  env: { appName: 'node stub', language: 'en', machineId: 'stub', sessionId: 'stub', uiKind: 1 },
  Uri: { parse: (text) => ({ toString: () => text, fsPath: text, scheme: 'file' }), file: (p) => ({ toString: () => `file://${p}`, fsPath: p, scheme: 'file' }) },
  workspace: namespace({
    getConfiguration: () => configuration,
    textDocuments: [],
    workspaceFolders: undefined,
    notebookDocuments: [],
  }),
  window: namespace({
    createOutputChannel: () => outputChannel,
    showErrorMessage: (message) => {
      shownErrors.push(String(message));
      return Promise.resolve(undefined);
    },
    visibleTextEditors: [],
    activeTextEditor: undefined,
  }),
  languages: namespace({}),
  commands: namespace({ executeCommand: () => Promise.resolve(undefined) }),
  extensions: namespace({ all: [] }),
});

const originalLoad = Module._load;
Module._load = function load(request, parent, isMain) {
  if (request === 'vscode') {
    return vscodeStub;
  }
  return originalLoad.call(this, request, parent, isMain);
};

async function main() {
  const manifest = require(path.join(unpacked, 'extension', 'package.json'));
  const entry = path.join(unpacked, 'extension', manifest.main);
  const extension = require(entry);
  const subscriptions = [];
  const context = { subscriptions, extensionPath: path.join(unpacked, 'extension') };
  await extension.activate(context);
  // The client is the first subscription activate pushes; its state 2 is `State.Running`.
  const client = subscriptions.find((s) => s && typeof s.isRunning === 'function');
  const running = Boolean(client && client.isRunning());
  const serverName = client && client.initializeResult && client.initializeResult.serverInfo
    ? client.initializeResult.serverInfo.name
    : null;
  await extension.deactivate();
  console.log(JSON.stringify({
    main: manifest.main,
    exports: Object.keys(extension).sort(),
    running,
    serverName,
    shownErrors,
  }));
}

main().then(
  () => process.exit(0),
  (error) => {
    console.error(`cannot load the extension: ${error && error.stack ? error.stack : error}`);
    process.exit(1);
  },
);
