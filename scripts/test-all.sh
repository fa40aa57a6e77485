#!/usr/bin/env bash
# Runs every test of bottlegym, installing what the tests need first: formatting, lints, the Rust
# test suites (unit, integration, doc tests), the programs the Python tests run, the Python package
# (built from bindings/ with maturin), its stub check and the Python tests.
# This is the README's test command; .ci/run runs exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."

started=$SECONDS
step_started=$SECONDS
in_step=false
# Prints how long the previous step took, then the name of the next one.
step() {
    if $in_step; then
        echo "   ($((SECONDS - step_started)) s)"
    fi
    in_step=true
    step_started=$SECONDS
    echo "== $*"
}

pip_install() {
    python3 -m pip install --quiet --disable-pip-version-check --no-warn-conflicts "$@"
}

step "installing test requirements (PyPI)"
pip_install -r tests/requirements.txt
step "installing torch (CPU use, without the optional CUDA extras) and stable-baselines3 (PyPI)"
# --no-deps: torch's metadata pulls triton, cusolver and more that a CPU run never loads; the
# file lists what torch does load, tests/requirements.txt the pure-Python dependencies.
pip_install --no-deps -r tests/python/requirements-torch.txt

step "installing Chromium (Debian's packages; the report page's test loads report.html in it)"
if command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1; then
    echo "   already installed: $(command -v chromium || command -v chromium-browser)"
else
    as_root=()
    if [ "$(id -u)" -ne 0 ]; then
        as_root=(sudo -n)
    fi
    "${as_root[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends chromium >/dev/null
fi

step "cargo fmt"
cargo fmt --all -- --check
# clippy and cargo doc in the release profile: their build scripts and proc macros are then the
# ones `cargo test --release` below uses, compiled once rather than again for the dev profile.
step "cargo clippy (release profile)"
cargo clippy --workspace --all-targets --release --quiet -- -D warnings
step "cargo doc (warnings denied)"
# The Rust API reference the documentation site links to; it reuses clippy's checked metadata.
RUSTDOCFLAGS="-D warnings" cargo doc --release --no-deps --workspace --quiet
# One build profile and one feature resolution for the tests, the tests' programs and the wheel:
# the dependencies (rapier, parry, nalgebra, clarabel, ...) are compiled once, not for the dev
# profile and again for release. Debug assertions stay on in plain `cargo test`.
step "cargo test --release"
cargo test --release --quiet
step "maturin build --release: the package's wheel (one abi3 wheel, cp39-abi3), installed"
# The same cargo build as `pip install ./bindings`: it reuses the release artifacts of the steps
# above and compiles only bindings/'s crates. The tests then import the wheel a user would
# install (tagged for this host's glibc; scripts/build-wheel.sh builds the manylinux2014 one).
wheel_dir=target/wheels-test
rm -rf "$wheel_dir"
python3 -m maturin build --release --quiet --manifest-path bindings/Cargo.toml -o "$wheel_dir"
wheel=$(realpath "$wheel_dir"/bottlegym-*-cp39-abi3-*.whl)
ls -l "$wheel"
# --force-reinstall: pip skips a wheel of the version already installed; --no-deps: the
# dependencies came with tests/requirements.txt.
pip_install --force-reinstall --no-deps "$wheel"

# mypy.stubtest is one single-threaded process (about 50 s), and the wheel's smoke test in a fresh
# venv mostly waits on pip: both start beside the build of the tests' programs. The smoke test's
# verdict comes after that build; stubtest's after pytest, which starts beside its end. From
# temporary folders, so that mypy's cache and the venv stay out of the work tree.
stubtest_dir=$(mktemp -d)
clean_venv=$(mktemp -d)
stubtest_pid="" smoke_pid=""
# Whichever way the script ends, no background check outlives it (its commands first, then its
# subshell) and no temporary folder stays. A check's pid is cleared once it has been waited for.
cleanup() {
    for pid in $stubtest_pid $smoke_pid; do
        pkill -P "$pid" 2>/dev/null || true
        kill "$pid" 2>/dev/null || true
    done
    rm -rf "$stubtest_dir" "$clean_venv" "$clean_venv.out"
}
trap cleanup EXIT
(cd "$stubtest_dir" && python3 -m mypy.stubtest bottlegym._bottlegym) >"$stubtest_dir/out" 2>&1 &
stubtest_pid=$!
# The wheel in a fresh venv without cargo or rustc on PATH (tests/wheel/smoke.py); its
# dependencies come from PyPI, nothing is built (--only-binary).
smoke=$PWD/tests/wheel/smoke.py
(
    set -e
    cd "$clean_venv"
    python3 -m venv "$clean_venv"
    export PATH="$clean_venv/bin:/usr/bin:/bin"
    if command -v cargo || command -v rustc; then
        echo "cargo or rustc on the fresh venv's PATH" >&2
        exit 1
    fi
    python -m pip install --quiet --disable-pip-version-check --only-binary :all: "$wheel"
    python "$smoke"
) >"$clean_venv.out" 2>&1 &
smoke_pid=$!

# The programs and the example the Python tests run (tests/release_build.py names them); the
# other benchmark programs and the criterion benches are checked by clippy above, and built when
# they are run (`cargo bench`, `cargo run --release --bin`).
step "the programs the Python tests run (tests/release_build.py; mypy.stubtest and the wheel's smoke test beside it)"
python3 tests/release_build.py

# Waits for a background check, prints its report, and stops the script if it failed.
report() {
    local name=$1 pid=$2 out=$3 rc=0
    wait "$pid" || rc=$?
    cat "$out"
    if [ "$rc" -ne 0 ]; then
        echo "$name failed" >&2
        exit "$rc"
    fi
}
step "the wheel in a fresh venv without cargo or rustc on PATH (tests/wheel/smoke.py; started with the programs)"
report "the wheel's smoke test" "$smoke_pid" "$clean_venv.out"
smoke_pid=""
step "pytest (mypy.stubtest finishing beside its start)"
set +e
# tests/python/test_stubs.py would run the same check as the stubtest started above. Two workers,
# one per core; the tests that start Ray share one (tests/conftest.py). `-rs` names every skipped
# test with its reason in the summary (the one expected: test_stubs.py, for the reason above).
BOTTLEGYM_STUBTEST_DONE=1 python3 -m pytest tests -q -n 2 --dist loadgroup --durations=25 -rs
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
    # pytest exits 5 when it collects nothing; that is not a failure of the Rust suites above.
    echo "pytest collected no tests"
    rc=0
fi
step "mypy.stubtest bottlegym._bottlegym (started with the programs)"
report "mypy.stubtest" "$stubtest_pid" "$stubtest_dir/out"
stubtest_pid=""
echo "   ($((SECONDS - step_started)) s; $((SECONDS - started)) s in all)"
exit "$rc"
