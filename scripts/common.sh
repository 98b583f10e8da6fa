# SPDX-License-Identifier: GPL-3.0-or-later
# Shared by scripts/demo and scripts/test: configure and build one build directory.
# Usage: manhole_build DIR [extra cmake args...]
manhole_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
manhole_jobs="${MANHOLE_JOBS:-$(nproc)}"
manhole_build() {
  local dir="$1"; shift
  local launcher=()
  if command -v ccache >/dev/null 2>&1; then
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
    # Paths under the checkout are hashed relative to it and the build directory is not hashed, so a
    # fresh clone anywhere (CI's, a developer's second worktree) reuses the objects another clone of the
    # same sources compiled; system headers keep their absolute paths.
    export CCACHE_BASEDIR="$manhole_root" CCACHE_NOHASHDIR=true
    export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-20G}"
  fi
  echo "== configure $dir" >&2
  cmake -S "$manhole_root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE="${MANHOLE_BUILD_TYPE:-RelWithDebInfo}" \
        "${launcher[@]}" "$@" >&2
  echo "== build $dir (-j$manhole_jobs)" >&2
  cmake --build "$dir" -j "$manhole_jobs" >&2
}
