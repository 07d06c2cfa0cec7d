#!/usr/bin/env bash
# make docker-check: the Docker image's install path without a Docker engine. Builds a minimal root
# file system of the image's Debian release from Debian's packages (debootstrap), copies the
# committed tree into it, runs scripts/image.sh there (chroot) as the Dockerfile does, and then
# `grasp-transfer demo` inside it. Needs root and debootstrap (apt-get install debootstrap);
# DRAKE_MODELS_DIR, when set, is mounted read-only into the root (the model package Drake would
# otherwise download). Long (a fresh install of every wheel): not part of `make test`.
#   ROOTFS=DIR  where the root file system goes (default /var/tmp/grasp-transfer-rootfs; kept, so a
#               second run reuses the base system)
set -euo pipefail
cd "$(dirname "$0")/.."
RELEASE=$(sed -n 's/^FROM debian:\([a-z]*\)-slim$/\1/p' Dockerfile)
[ -n "$RELEASE" ] || { echo "docker-check: the Dockerfile's FROM is not debian:<release>-slim" >&2; exit 2; }
[ "$(id -u)" -eq 0 ] || { echo "docker-check: needs root (debootstrap, chroot)" >&2; exit 2; }
command -v debootstrap >/dev/null || { echo "docker-check: install debootstrap first" >&2; exit 2; }
ROOTFS="${ROOTFS:-/var/tmp/grasp-transfer-rootfs}"
if [ ! -x "$ROOTFS/usr/bin/apt-get" ]; then
  echo "docker-check: debootstrap --variant=minbase $RELEASE $ROOTFS"
  debootstrap --variant=minbase "$RELEASE" "$ROOTFS" http://deb.debian.org/debian >/dev/null
fi
mounts=()
cleanup() { for ((i=${#mounts[@]}-1; i>=0; i--)); do umount -l "${mounts[$i]}" 2>/dev/null || true; done; }
trap cleanup EXIT
bind() { mkdir -p "$ROOTFS$2"; mount --bind "$1" "$ROOTFS$2"; mount -o remount,bind,ro "$ROOTFS$2" 2>/dev/null || true; mounts+=("$ROOTFS$2"); }
mkdir -p "$ROOTFS/proc" "$ROOTFS/dev"
mount -t proc proc "$ROOTFS/proc"; mounts+=("$ROOTFS/proc")
mount --bind /dev "$ROOTFS/dev"; mounts+=("$ROOTFS/dev")
# The host's name resolution and certificate store (a network that inspects TLS adds its own CA).
cp /etc/resolv.conf "$ROOTFS/etc/resolv.conf"
[ -f /etc/ssl/certs/ca-certificates.crt ] && mkdir -p "$ROOTFS/etc/ssl/certs" && \
  cp /etc/ssl/certs/ca-certificates.crt "$ROOTFS/etc/ssl/certs/ca-certificates.crt"
env_args=(HOME=/root PATH=/opt/venv/bin:/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8)
for v in $(env | sed -n 's/^\(PIP_[A-Z_]*\)=.*/\1/p'); do env_args+=("$v=${!v}"); done
if [ -n "${DRAKE_MODELS_DIR:-}" ]; then bind "$DRAKE_MODELS_DIR" /drake_models; env_args+=(DRAKE_MODELS_DIR=/drake_models); fi
[ -d /opt/wheels ] && bind /opt/wheels /opt/wheels
rm -rf "$ROOTFS/opt/grasp-transfer" && mkdir -p "$ROOTFS/opt/grasp-transfer"
git archive HEAD | tar -x -C "$ROOTFS/opt/grasp-transfer"
echo "docker-check: scripts/image.sh in the $RELEASE root (as the Dockerfile's RUN)"
t0=$(date +%s)
chroot "$ROOTFS" /usr/bin/env -i "${env_args[@]}" bash /opt/grasp-transfer/scripts/image.sh
echo "docker-check: installed in $(( $(date +%s) - t0 )) s; python: $(chroot "$ROOTFS" /opt/venv/bin/python --version)"
echo "docker-check: grasp-transfer demo in the $RELEASE root"
chroot "$ROOTFS" /usr/bin/env -i "${env_args[@]}" bash -c \
  'cd / && grasp-transfer demo --no-html --out /tmp/docker-check-results' 
echo "docker-check: passed (the image's install path and its default command ran on $RELEASE)"
