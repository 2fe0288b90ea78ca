#!/usr/bin/env bash
# Installs the packages tokenize.js needs (vscode-textmate, vscode-oniguruma) into test/node_modules
# (gitignored), at the versions of package-lock.json. runtime/tests/editors.rs skips the TextMate check,
# saying why, when node or these packages are missing.
set -euo pipefail
cd "$(dirname "$0")"
npm ci --no-audit --no-fund --loglevel=error
