#!/usr/bin/env bash
# Regenerates python/msmpy/_core.pyi from the built module: the docstrings are the C++ ones,
# written once in cpp/bindings/. tests/python/test_bindings.py checks the file is current.
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(mktemp -d)
python -m pybind11_stubgen msmpy._core -o "$out" --numpy-array-use-type-var >/dev/null
cp "$out/msmpy/_core.pyi" python/msmpy/_core.pyi
rm -rf "$out"
echo "wrote python/msmpy/_core.pyi"
