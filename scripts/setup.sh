#!/usr/bin/env bash
# One command on a fresh Debian 12 machine: install what is missing, build the release preset,
# and run the main job (the throughput benchmark of every registered env).
set -euo pipefail
cd "$(dirname "$0")/.."
# As scripts/test.sh: ccache keys on paths relative to the checkout, so the test suite's builds
# (and its wheel stage's clean copy) reuse this build's objects.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$(pwd)}"

scripts/install_deps.sh
cmake --preset release
cmake --build --preset release
ln -sfn release/apps/shoal build/shoal
scripts/fetch_mnist.sh
build/shoal bench "$@"
