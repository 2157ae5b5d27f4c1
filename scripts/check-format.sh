#!/usr/bin/env bash
# Fails, listing the files, when a tracked C++ file differs from what
# clang-format-14 makes of it with the committed .clang-format. With --fix it
# rewrites those files instead.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
mapfile -t files < <(git ls-files '*.cpp' '*.cc' '*.h' '*.hpp')
if [[ ${1:-} == --fix ]]; then
  clang-format-14 -i "${files[@]}"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  clang-format-14 --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if ((${#bad[@]})); then
  echo "check-format: ${#bad[@]} files differ from clang-format-14 (.clang-format):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  echo "check-format: bash scripts/check-format.sh --fix rewrites them" >&2
  exit 1
fi
echo "check-format: ${#files[@]} files formatted"
