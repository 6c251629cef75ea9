#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Lines of every function of the sources (tests left out), longest last, and
# the longest source files: the measure of issue 15 (no function over 150
# lines, no file over 800). Uses universal-ctags' end lines (Debian package
# universal-ctags).
#   scripts/function_lengths.sh [N]    (default: the 15 longest of each)
set -euo pipefail
cd "$(dirname "$0")/.."
N="${1:-15}"
command -v ctags >/dev/null || { echo "needs ctags (universal-ctags)" >&2; exit 1; }
files=$(git ls-files '*.cc' '*.h' '*.inc' | grep -v '_test\.cc$' | grep -v '^tests/')
echo "== functions (lines file function)"
for f in $files; do
  ctags --fields=+ne --kinds-c++=f --language-force=c++ -o - "$f" 2>/dev/null |
    awk -F'\t' -v f="$f" '{l=""; e="";
      for (i = 1; i <= NF; i++) { if ($i ~ /^line:/) l = substr($i, 6); if ($i ~ /^end:/) e = substr($i, 5) }
      if (e != "") print e - l + 1, f, $1}'
done | sort -n | tail -n "$N"
echo "== files (lines file)"
# shellcheck disable=SC2086
wc -l $files | grep -v ' total$' | sort -n | tail -n "$N"
