#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# check_exports.sh LIB MAX [+SYMBOL | -REGEX]...
# What a shared library exports (nm -D --defined-only, demangled): at most MAX symbols, every +SYMBOL
# (a fixed string, e.g. "manhole::detection::Detector::create(") among them, no symbol matching a
# -REGEX (extended regular expression: internals, other libraries' template instantiations).
# Prints "exports OK" when all hold (the ctest's pass expression).
set -euo pipefail
lib="$1"
max="$2"
shift 2
syms="$(nm -D --defined-only "$lib" | c++filt)"
n="$(grep -c . <<<"$syms")"
echo "$lib: $n exported symbols (at most $max)"
status=0
if (( n > max )); then
  echo "more than $max exported symbols"
  status=1
fi
for arg in "$@"; do
  case "$arg" in
    +*)
      if ! grep -qF -- "${arg:1}" <<<"$syms"; then
        echo "not exported: ${arg:1}"
        status=1
      fi ;;
    -*)
      if grep -E -- "${arg:1}" <<<"$syms"; then
        echo "exported, but internal: matches ${arg:1}"
        status=1
      fi ;;
    *) echo "check_exports.sh: argument '$arg' is neither +SYMBOL nor -REGEX"; exit 2 ;;
  esac
done
if (( status == 0 )); then echo "exports OK"; fi
exit "$status"
