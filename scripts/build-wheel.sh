#!/usr/bin/env bash
# Builds the release files of the Python package into dist/ (or the folder given as $1):
#   - one abi3 wheel for every CPython from 3.9 on, tagged manylinux2014 (manylinux_2_17: glibc
#     2.17 and later), linked with zig (PyPI `ziglang`, installed here when missing) so that it
#     needs no newer glibc than that. A plain `maturin build` on this host only reaches the
#     host's glibc (manylinux_2_35);
#   - the sdist, with the workspace's .cargo/config.toml added (maturin leaves it out), so that a
#     wheel built from the sdist keeps the AVX2 flag.
# Then it installs the wheel in a fresh venv of each interpreter of SMOKE_PYTHONS (default: the
# one that builds, PYTHON or python3), without cargo or rustc on PATH, and runs
# tests/wheel/smoke.py there, e.g.
#   SMOKE_PYTHONS="$HOME/.pyenv/versions/3.9.18/bin/python3.9 python3.13" bash scripts/build-wheel.sh
#
# Not part of the test command (scripts/test-all.sh builds and tests a host wheel): zig's linker
# and the glibc 2.17 target are a second full compile of the workspace, about 10 min on 2 cores.
# It builds in target/zig (CARGO_TARGET_DIR to change), apart from the tests' target/, so that
# the two builds neither wait for nor evict each other.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD

out=$(realpath -m "${1:-dist}")
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$repo/target/zig}
python=${PYTHON:-python3}

pip_install() {
    "$python" -m pip install --quiet --disable-pip-version-check "$@"
}

if ! "$python" -m maturin --version >/dev/null 2>&1; then
    pip_install 'maturin>=1.9.4,<2'
fi
if ! "$python" -m ziglang version >/dev/null 2>&1; then
    pip_install ziglang
fi
echo "== $("$python" -m maturin --version), zig $("$python" -m ziglang version)"

version=$(sed -n 's/^version = "\(.*\)"$/\1/p' Cargo.toml | head -n 1)
mkdir -p "$out"
rm -f "$out"/bottlegym-"$version"-*.whl "$out"/bottlegym-"$version".tar.gz

echo "== the wheel (maturin build --release --zig, manylinux2014)"
"$python" -m maturin build --release --zig --compatibility manylinux2014 \
    --manifest-path bindings/Cargo.toml -o "$out"
wheel=$(ls "$out"/bottlegym-"$version"-cp39-abi3-*manylinux_2_17*.whl)

echo "== the sdist (maturin sdist), with .cargo/config.toml added"
"$python" -m maturin sdist --manifest-path bindings/Cargo.toml -o "$out"
sdist=$out/bottlegym-$version.tar.gz
"$python" - "$sdist" "bottlegym-$version" <<'EOF'
import io
import sys
import tarfile

sdist, root = sys.argv[1:]
with tarfile.open(sdist, "r:gz") as tar:
    members = [(m, tar.extractfile(m).read() if m.isfile() else None) for m in tar.getmembers()]
with tarfile.open(sdist, "w:gz", format=tarfile.PAX_FORMAT) as tar:
    for member, data in members:
        if member.name == f"{root}/.cargo/config.toml":
            continue
        tar.addfile(member, io.BytesIO(data) if data is not None else None)
    with open(".cargo/config.toml", "rb") as f:
        data = f.read()
    info = tarfile.TarInfo(f"{root}/.cargo/config.toml")
    info.size, info.mode, info.mtime = len(data), 0o644, members[0][0].mtime
    tar.addfile(info, io.BytesIO(data))
EOF
tar -tzf "$sdist" | grep -qx "bottlegym-$version/.cargo/config.toml"

venvs=()
trap 'rm -rf "${venvs[@]}"' EXIT
for smoke_python in ${SMOKE_PYTHONS:-$python}; do
    echo "== the wheel in a fresh venv without cargo or rustc on PATH ($("$smoke_python" --version))"
    venv=$(mktemp -d)
    venvs+=("$venv")
    "$smoke_python" -m venv "$venv"
    (
        cd "$venv"
        export PATH="$venv/bin:/usr/bin:/bin"
        if command -v cargo >/dev/null || command -v rustc >/dev/null; then
            echo "cargo or rustc on the fresh venv's PATH" >&2
            exit 1
        fi
        python -m pip install --quiet --disable-pip-version-check --only-binary :all: "$wheel"
        python "$repo/tests/wheel/smoke.py"
    )
done

echo "== built:"
ls -l "$wheel" "$sdist"
