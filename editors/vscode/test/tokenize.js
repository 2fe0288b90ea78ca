#!/usr/bin/env node
// Tokenises a file with the extension's TextMate grammar (syntaxes/coco.tmLanguage.json) the way VS Code
// does, with vscode-textmate and the Oniguruma regex engine compiled to WebAssembly, and prints the tokens
// as one JSON array: {"line": 0-based, "start": column, "end": column, "scopes": [...]}, columns in UTF-16
// units. runtime/tests/editors.rs runs it and checks the scopes; `install.sh` installs the two packages.
//
// Usage: node tokenize.js FILE

'use strict';

const fs = require('fs');
const path = require('path');
const vsctm = require('vscode-textmate');
const oniguruma = require('vscode-oniguruma');

const grammarPath = path.join(__dirname, '..', 'syntaxes', 'coco.tmLanguage.json');

async function main() {
  const file = process.argv[2];
  if (!file) {
    throw new Error('usage: node tokenize.js FILE');
  }
  const wasm = fs.readFileSync(path.join(path.dirname(require.resolve('vscode-oniguruma')), 'onig.wasm'));
  await oniguruma.loadWASM(wasm.buffer.slice(wasm.byteOffset, wasm.byteOffset + wasm.byteLength));
  const registry = new vsctm.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
      createOnigString: (text) => new oniguruma.OnigString(text),
    }),
    loadGrammar: async (scopeName) => (scopeName === 'source.coco'
      ? vsctm.parseRawGrammar(fs.readFileSync(grammarPath, 'utf8'), grammarPath)
      : null),
  });
  const grammar = await registry.loadGrammar('source.coco');
  if (!grammar) {
    throw new Error(`cannot load ${grammarPath}`);
  }
  const lines = fs.readFileSync(file, 'utf8').split(/\r?\n/);
  const tokens = [];
  let ruleStack = vsctm.INITIAL;
  lines.forEach((line, lineIdx) => {
    const result = grammar.tokenizeLine(line, ruleStack);
    for (const token of result.tokens) {
      tokens.push({ line: lineIdx, start: token.startIndex, end: token.endIndex, scopes: token.scopes });
    }
    ruleStack = result.ruleStack;
  });
  process.stdout.write(`${JSON.stringify(tokens)}\n`);
}

main().catch((error) => {
  process.stderr.write(`tokenize.js: ${error.message}\n`);
  process.exit(1);
});
