#!/usr/bin/env bash
# Installs, at the versions of the package-lock.json files, the npm packages two tests need (both into
# gitignored node_modules folders):
# - test/: vscode-textmate and vscode-oniguruma for tokenize.js (runtime/lsp/tests/editors.rs);
# - the extension itself: vscode-languageclient, esbuild and @vscode/vsce, to package the .vsix and load it
#   (runtime/cli/tests/vscode_package.rs).
# Both tests skip, saying why, when node or these packages are missing.
set -euo pipefail
cd "$(dirname "$0")"
npm ci --no-audit --no-fund --loglevel=error
cd ..
npm ci --no-audit --no-fund --loglevel=error
