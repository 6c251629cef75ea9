#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Formats the C++ sources with clang-format 14 and the repository's
# .clang-format (STYLE.md).
#   scripts/format.sh           rewrite every tracked .h / .cc in place
#   scripts/format.sh --check   list the files that are not formatted and
#                               fail (scripts/test.sh runs this)
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format=clang-format-14
command -v "$clang_format" > /dev/null || clang_format=clang-format
command -v "$clang_format" > /dev/null || {
  echo "format.sh: clang-format 14 not found (Debian package clang-format)" >&2
  exit 1
}
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.h' '*.cc')
else
  mapfile -t files < <(find . -path ./build -prune -o \( -name '*.h' -o -name '*.cc' \) -print | sed 's|^\./||' | sort)
fi
if [ "${1:-}" = "--check" ]; then
  bad=()
  for f in "${files[@]}"; do
    "$clang_format" --dry-run --Werror "$f" > /dev/null 2>&1 || bad+=("$f")
  done
  if [ ${#bad[@]} -gt 0 ]; then
    echo "format.sh: ${#bad[@]} file(s) not formatted (run scripts/format.sh):" >&2
    printf '  %s\n' "${bad[@]}" >&2
    exit 1
  fi
  echo "format.sh: ${#files[@]} files formatted"
else
  "$clang_format" -i "${files[@]}"
fi
