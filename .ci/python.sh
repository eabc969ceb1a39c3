#!/usr/bin/env bash
# CI step for the Python package (python/, issue 26): in a fresh virtual environment, build the
# wheel with maturin, install it, and run its tests with pytest, the `tsph` command alongside for
# the bit-identity check (the same checksums from `tsph.run` and `tsph run`).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
venv=$(mktemp -d)
trap 'rm -rf "$venv"' EXIT

echo "== python: venv, maturin, the wheel"
python3 -m venv "$venv"
"$venv/bin/pip" install -q --upgrade pip
"$venv/bin/pip" install -q maturin numpy pytest dask distributed
"$venv/bin/maturin" build --release -m python/Cargo.toml --out "$venv/wheels"
"$venv/bin/pip" install -q "$venv"/wheels/tsph-*.whl

echo "== python: the tsph command (for the bit-identity check)"
cargo build --release -p tsph-host
export TSPH_BIN="$root/target/release/tsph"

echo "== python: pytest"
# From outside the source tree: the installed wheel is what is tested.
cd "$venv"
"$venv/bin/python" -m pytest -q "$root/python/tests"
