// The VS Code client of the CoCo language server: starts `coco lsp` (the path from the `coco.server.path`
// setting, `coco` on the PATH by default) for `.coco` files and connects it with vscode-languageclient
// over stdio. Diagnostics, hover, go to definition, completion and the outline come from the server; the
// highlighting stays with the TextMate grammar. Changing the setting restarts the server.

'use strict';

const vscode = require('vscode');
const { LanguageClient } = require('vscode-languageclient/node');

let client;

function serverPath() {
  const configured = vscode.workspace.getConfiguration('coco').get('server.path');
  return typeof configured === 'string' && configured.trim() !== '' ? configured.trim() : 'coco';
}

async function start(context) {
  const command = serverPath();
  const serverOptions = { command, args: ['lsp'] };
  const clientOptions = {
    documentSelector: [{ scheme: 'file', language: 'coco' }, { scheme: 'untitled', language: 'coco' }],
  };
  const starting = new LanguageClient('coco', 'CoCo language server', serverOptions, clientOptions);
  try {
    await starting.start();
  } catch (error) {
    const reason = error instanceof Error ? error.message : String(error);
    // A client whose start failed cannot be stopped (vscode-languageclient throws), so it is not kept.
    vscode.window.showErrorMessage(
      `CoCo: cannot start the language server \`${command} lsp\` (${reason}). ` +
        'Set `coco.server.path` to the coco binary.',
    );
    client = undefined;
    return;
  }
  client = starting;
  context.subscriptions.push(client);
}

async function stop() {
  if (client && client.isRunning()) {
    await client.stop();
  }
  client = undefined;
}

async function activate(context) {
  await start(context);
  context.subscriptions.push(
    vscode.workspace.onDidChangeConfiguration(async (event) => {
      if (event.affectsConfiguration('coco.server.path')) {
        await stop();
        await start(context);
      }
    }),
  );
}

async function deactivate() {
  await stop();
}

module.exports = { activate, deactivate };
