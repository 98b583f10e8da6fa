#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# find_package(manhole) refuses a consumer whose compiler flags give Eigen another alignment than the
# library was built with (issue 14 §2): install the build tree into a temporary prefix, configure
# examples/consumer-geometry against it with the same flags (must work) and with -mavx (x86-64: Eigen
# then aligns to 32 bytes; must fail, naming the alignment).
# Usage: check_eigen_align.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$1"; source_dir="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$source_dir/examples/consumer-geometry" -B "$work/same" -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/same.log" 2>&1 \
  || { cat "$work/same.log" >&2; echo "the same flags were refused" >&2; exit 1; }
case "$(uname -m)" in
  x86_64)
    if cmake -S "$source_dir/examples/consumer-geometry" -B "$work/avx" -DCMAKE_PREFIX_PATH="$work/prefix" \
         -DCMAKE_CXX_FLAGS=-mavx >"$work/avx.log" 2>&1; then
      echo "-mavx was accepted against a library built with 16-byte Eigen alignment" >&2; exit 1
    fi
    grep -q "built with EIGEN_MAX_STATIC_ALIGN_BYTES=16" "$work/avx.log" || { cat "$work/avx.log" >&2; exit 1; }
    echo "eigen alignment check OK: -mavx refused"
    ;;
  *) echo "eigen alignment check OK: same flags accepted (no -mavx on $(uname -m))" ;;
esac
