#!/usr/bin/env bash
# Profile-guided build of the `bottlegym` CLI and the benchmark programs into target/pgo/release/.
#
#   bash benchmarks/pgo/build.sh
#
# 1. builds them instrumented (target/pgo, its own target directory: target/release is untouched),
# 2. runs the quick paper reproduction with them to record which branches and calls are hot,
# 3. merges the profiles with an llvm-profdata of rustc's own LLVM version,
# 4. builds them again with the profile.
#
# A profile only steers inlining, block layout and register allocation: Rust keeps IEEE semantics
# whatever the optimiser knows, so every episode comes out bit for bit as from `cargo build
# --release` (benchmarks/README.md, "Profile-guided build"). It takes about six minutes on two cores.
set -euo pipefail
cd "$(dirname "$0")/../.."

# Cargo ignores the configuration's target flags when either is set, and with them this script's.
if [ -n "${RUSTFLAGS:-}${CARGO_ENCODED_RUSTFLAGS:-}" ]; then
  echo "error: unset RUSTFLAGS and CARGO_ENCODED_RUSTFLAGS: cargo would drop the profile flags for them" >&2
  exit 1
fi
# Cargo splits flags from the environment at spaces.
case "$PWD" in
  *[[:space:]]*)
    echo "error: the checkout's path has a space ($PWD); cargo would split the profile's path at it" >&2
    exit 1
    ;;
esac

llvm_major=$(rustc -vV | sed -n 's/^LLVM version: \([0-9]*\).*/\1/p')
host=$(rustc -vV | sed -n 's/^host: //p')
sysroot_tool="$(rustc --print sysroot)/lib/rustlib/$host/bin/llvm-profdata"

# An llvm-profdata of another LLVM version cannot read rustc's raw profiles.
is_matching() {
  local version
  command -v "$1" >/dev/null 2>&1 || return 1
  version=$("$1" --version 2>/dev/null) || return 1
  [[ "$version" == *"LLVM version $llvm_major."* ]]
}
find_profdata() {
  local c
  for c in "$sysroot_tool" "llvm-profdata-$llvm_major" "/usr/lib/llvm-$llvm_major/bin/llvm-profdata" llvm-profdata; do
    if is_matching "$c"; then
      echo "$c"
      return 0
    fi
  done
  return 1
}

if [ -n "${LLVM_PROFDATA:-}" ]; then
  if ! is_matching "$LLVM_PROFDATA"; then
    echo "error: LLVM_PROFDATA=$LLVM_PROFDATA is not an llvm-profdata of LLVM $llvm_major (rustc's)" >&2
    exit 1
  fi
  profdata=$LLVM_PROFDATA
elif ! profdata=$(find_profdata); then
  echo "pgo: no llvm-profdata of LLVM $llvm_major (rustc's); installing one" >&2
  rustup component add llvm-tools >/dev/null 2>&1 ||
    { [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null &&
      apt-get update >/dev/null 2>&1 &&
      DEBIAN_FRONTEND=noninteractive apt-get install -y "llvm-$llvm_major" >/dev/null 2>&1; } || true
  if ! profdata=$(find_profdata); then
    echo "error: PGO needs llvm-profdata of LLVM $llvm_major, the version of rustc's LLVM." >&2
    echo "  Install it with 'rustup component add llvm-tools' or 'apt-get install llvm-$llvm_major'," >&2
    echo "  or point LLVM_PROFDATA at one." >&2
    exit 1
  fi
fi
echo "pgo: merging with $profdata" >&2

export CARGO_TARGET_DIR=target/pgo
data="$PWD/target/pgo/profiles"
# The target-specific variable is joined with .cargo/config.toml's flags (AVX2), where RUSTFLAGS
# would replace them.
flags_var="CARGO_TARGET_$(echo "$host" | tr 'a-z.-' 'A-Z__')_RUSTFLAGS"
build() {
  env "$flags_var=$1" cargo build --release --locked -p bottlegym-agents --bin bottlegym \
    -p bottlegym-benchmarks --bins
}

rm -rf "$data" target/pgo/train
build "-Cprofile-generate=$data"
target/pgo/release/bottlegym reproduce --scale quick --out target/pgo/train --quiet >/dev/null
"$profdata" merge -o target/pgo/merged.profdata "$data"
build "-Cprofile-use=$PWD/target/pgo/merged.profdata"
echo "pgo: built target/pgo/release/bottlegym and the benchmark programs beside it" >&2
