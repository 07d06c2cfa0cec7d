#!/usr/bin/env bash
# What the Docker image runs to install itself, on its Debian base (and what `make docker-check`
# runs in a Debian root file system built from Debian's packages, to prove the image's path without a
# Docker engine): Debian's own Python (3.13 on Debian 13), then the one set-up script with the
# runtime extras only (Ray and pyarrow for `batch`; no test or lint tools).
set -euo pipefail
cd "$(dirname "$0")/.."
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends python3 python3-venv ca-certificates >/dev/null
VENV="${VENV:-/opt/venv}" EXTRAS="${EXTRAS:-batch}" bash scripts/setup.sh
rm -rf /var/lib/apt/lists/* /root/.cache/pip
