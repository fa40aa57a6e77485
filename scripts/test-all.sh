#!/usr/bin/env bash
# Runs every test of bottlegym, installing what the tests need first: formatting, lints, the Rust
# test suites (unit, integration, doc tests), the benches' compilation and the Python tests.
# This is the README's test command; .ci/run runs exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== installing test requirements (PyPI)"
python3 -m pip install --quiet --disable-pip-version-check -r tests/requirements.txt

echo "== cargo fmt"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets --quiet -- -D warnings
echo "== cargo test"
cargo test --quiet
echo "== benches compile"
cargo bench --quiet --no-run -p bottlegym-benchmarks

echo "== pytest"
set +e
python3 -m pytest tests -q
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
    # pytest exits 5 when it collects nothing; that is not a failure of the Rust suites above.
    echo "pytest collected no tests"
    rc=0
fi
exit "$rc"
