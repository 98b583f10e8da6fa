#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The installed tool does not depend on the checkout it was built from (issue 14 §2): install the build
# tree into a temporary prefix, check that no installed binary or library names the source tree in its
# loaded data (`strings -d` skips the debug sections), move the prefix elsewhere, and run a study from
# another directory without MANHOLE_SHARED_DIR: it must find the calibration installed with it.
# Usage: check_relocated_install.sh BUILD_DIR SOURCE_DIR [EMULATOR] (a cross build's emulator command line,
# space separated, put in front of the moved tool)
set -euo pipefail
build="$1"; source_dir="$(cd "$2" && pwd)"
read -r -a emulator <<< "${3:-}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/first" >/dev/null
if strings -d "$work/first/bin/manhole" "$work/first"/lib/*.so* | grep -F "$source_dir"; then
  echo "installed files name the checkout $source_dir" >&2; exit 1
fi
test -f "$work/first/share/manhole/sensors/os0-64-rmf-owl.json" || { echo "the calibration is not installed" >&2; exit 1; }
mv "$work/first" "$work/moved"
mkdir "$work/elsewhere"
(cd "$work/elsewhere" && env -u MANHOLE_SHARED_DIR -u MANHOLE_SOURCE_DIR ${emulator[@]+"${emulator[@]}"} "$work/moved/bin/manhole" ablation \
   --study viewing-angle --quick --jobs 2 --out "$work/va" >/dev/null)
want="$work/moved/share/manhole/sensors/os0-64-rmf-owl.json"
if ! grep -qF "\"sensor\": \"$want\"" "$work/va/summary.json"; then
  echo "the moved tool did not use its own calibration ($want):" >&2
  grep '"sensor"' "$work/va/summary.json" >&2 || true
  exit 1
fi
echo "relocated install OK: $want"
