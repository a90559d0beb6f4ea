#!/usr/bin/env bash
# The layout and the linters, as `make lint` and the CTest test `lint` run them: black and
# flake8 on the Python (pyproject.toml, .flake8), clang-format on the C++ (.clang-format).
# `make format` repairs what the layout part finds.
set -uo pipefail
cd "$(dirname "$0")/.."
status=0
black --check -q dryconv tests || { echo "lint: black would reformat the files above (make format)"; status=1; }
flake8 dryconv tests || status=1
for f in fixes/*.cpp fixes/*.h tests/cpp/*.cpp; do
  if ! clang-format --style=file "$f" | cmp -s - "$f"; then
    echo "lint: clang-format would change $f (make format)"
    status=1
  fi
done
[ $status -eq 0 ] && echo "lint: black, flake8 and clang-format are content"
exit $status
