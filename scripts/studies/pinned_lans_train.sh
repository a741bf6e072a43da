#!/usr/bin/env bash
# Builds (once) the lans-train a study pins and prints its path: the commit and CMake flags of PIN_FILE
# (`commit <sha>` and `cmake_flags <flags>` lines), checked out in its own git worktree WORKTREE and
# built in WORKTREE/BUILD_NAME, so that every cell of the study is trained by the same binary whatever
# the repository's main is. Exit 2, with the reason on stderr, when the pin names no commit or flags or
# WORKTREE holds another commit.
#   bash scripts/studies/pinned_lans_train.sh PIN_FILE WORKTREE BUILD_NAME     (from the repository root)
set -euo pipefail
pin_file=$1 work=$2 build="$2/$3"
commit=$(awk '$1 == "commit" {print $2}' "$pin_file")
flags=$(sed -n 's/^cmake_flags //p' "$pin_file")
[ -n "$commit" ] && [ -n "$flags" ] || { echo "$pin_file names no commit or cmake_flags" >&2; exit 2; }
train="$build/examples/train/lans-train"
[ -e /usr/include/mujoco/mujoco.h ] && command -v cmake >/dev/null || bash scripts/install-deps.sh >&2
if [ ! -e "$work/.git" ]; then
  git worktree prune
  git worktree add --detach "$work" "$commit" >&2
fi
have=$(git -C "$work" rev-parse HEAD)
[ "$have" = "$commit" ] || { echo "$work is at $have, the binary $pin_file pins is $commit" >&2; exit 2; }
if [ ! -x "$train" ]; then
  # shellcheck disable=SC2086  # the flags are several words
  nice -n 19 cmake -S "$work" -B "$build" $flags >&2
  nice -n 19 cmake --build "$build" -j "$(nproc)" --target lans-train >&2
fi
echo "$train"
