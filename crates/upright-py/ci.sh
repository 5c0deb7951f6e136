#!/usr/bin/env bash
# CI of the Python package: a fresh venv (in a temporary directory) with the pinned
# tools (requirements-ci.txt, from the package index), the wheel built by maturin and
# installed, then pytest (the API, the rows against the `upright` command's, Ctrl-C,
# Dask on a 2-process LocalCluster) and examples/quickstart.ipynb run by nbclient.
# .ci/run calls it; it runs on its own too. PYTHON picks the interpreter (python3).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
python="${PYTHON:-python3}"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/upright-py-ci.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
# The package's own workspace shares the repository's target directory, so the
# dependencies built by `cargo build --release` are reused.
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$repo/target}"
step() { echo "== upright-py: $* (at ${SECONDS} s)"; }

step "cargo fmt --check"
cargo fmt --manifest-path "$here/Cargo.toml" -- --check
step "venv and pinned tools"
"$python" -m venv "$tmp/venv"
py="$tmp/venv/bin/python"
export PYO3_PYTHON="$py"
"$py" -m pip install --quiet --disable-pip-version-check -r "$here/requirements-ci.txt"
step "cargo clippy -D warnings"
# Not --release: it reuses the check build of the shared dependencies that .ci/run's
# `cargo clippy` made.
cargo clippy --manifest-path "$here/Cargo.toml" --all-targets -- -D warnings

step "build the wheel (abi3) and install it"
"$tmp/venv/bin/maturin" build --release --quiet --manifest-path "$here/Cargo.toml" \
    --interpreter "$py" --out "$tmp/wheels"
"$py" -m pip install --quiet --disable-pip-version-check --no-deps --force-reinstall "$tmp"/wheels/upright-*.whl

step "the upright command the rows are compared with"
cargo build --release --manifest-path "$repo/Cargo.toml" -p upright-cli
export UPRIGHT_CLI="$CARGO_TARGET_DIR/release/upright"

step "pytest"
# From the temporary directory: the tests import the installed wheel, not the source.
(cd "$tmp" && "$py" -m pytest -q -p no:cacheprovider "$here/tests")

step "examples/quickstart.ipynb"
(cd "$tmp" && MPLBACKEND=Agg "$py" "$here/run_notebook.py" "$repo/examples/quickstart.ipynb")
echo "== upright-py: done in ${SECONDS} s"
