#!/usr/bin/env bash
# One command on a fresh Debian 12 machine: install what is missing, build the release preset,
# and run the main job (the throughput benchmark of every registered env).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install_deps.sh
cmake --preset release
cmake --build --preset release
ln -sfn release/apps/shoal build/shoal
scripts/fetch_mnist.sh
build/shoal bench "$@"
