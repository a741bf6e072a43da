#!/usr/bin/env bash
# Fails, naming each file, when a C++ file of the source tree differs from what clang-format makes of it
# under the root .clang-format. Fix with: clang-format-14 -i FILE...
#   check_format.sh CLANG_FORMAT SOURCE_DIR
set -euo pipefail
format=${1:?clang-format program}
src=${2:?source directory}
cd "$src"
mapfile -t files < <(find include tests examples benchmarks \( -name '*.hpp' -o -name '*.cpp' -o -name '*.h' \) \
  -not -path 'tests/fuzz/corpus/*' | sort)
if [ "${#files[@]}" -lt 50 ]; then
  echo "check_format: only ${#files[@]} C++ files under $src; is this the source tree?" >&2
  exit 1
fi
bad=()
for f in "${files[@]}"; do
  "$format" --style=file --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ "${#bad[@]}" -gt 0 ]; then
  echo "check_format: ${#bad[@]} of ${#files[@]} files are not clang-formatted:" >&2
  printf '  %s\n' "${bad[@]}" >&2
  echo "fix: (cd $src && $format -i ${bad[*]})" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files formatted"
