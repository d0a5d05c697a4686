#!/usr/bin/env bash
# Build the image with podman where no registry is reachable: a Debian base made locally by debootstrap
# (once; it is reused while `podman image exists` says so), then the Dockerfile on top of it.
# The image is also tagged by a digest of its build context (the files .dockerignore lets in); when an image
# with that digest exists, it is tagged again and nothing is built.
#
#   deploy/container/build.sh [TAG]        (default tag viscospring:test)
#
# Nested and rootless hosts often refuse podman's default ulimits and crun's cgroup mode, so this uses
# runc and no default ulimits; pip inside the build trusts the host's certificate bundle.
set -euo pipefail
cd "$(dirname "$0")/../.."
TAG="${1:-viscospring:test}"
BASE="localhost/debian-py:bookworm"
export CONTAINERS_CONF="${CONTAINERS_CONF:-$(mktemp)}"
printf '[containers]\ndefault_ulimits = []\n' > "$CONTAINERS_CONF"
CERTS=/etc/ssl/certs/ca-certificates.crt

if ! podman image exists "$BASE"; then
  MIRROR="${DEBIAN_MIRROR:-http://deb.debian.org/debian}"
  ROOTFS="$(mktemp -d)"
  debootstrap --variant=minbase --include=python3,python3-venv,python3-pip,ca-certificates bookworm "$ROOTFS" "$MIRROR" >/dev/null
  tar -C "$ROOTFS" -c . | podman import - "$BASE" >/dev/null
  rm -rf "$ROOTFS"
fi

# The build context as the Dockerfile copies it: every file .dockerignore does not exclude, names and contents.
context_digest() {
  find Dockerfile pyproject.toml constraints.txt README.md app -type f \
      ! -path '*/__pycache__/*' ! -name '*.py[cod]' ! -name '*.nbi' ! -name '*.nbc' -print0 \
    | LC_ALL=C sort -z | xargs -0 sha256sum | sha256sum | cut -c1-16
}
CONTEXT_TAG="localhost/viscospring:context-$(context_digest)"
if podman image exists "$CONTEXT_TAG"; then
  podman tag "$CONTEXT_TAG" "$TAG"
  echo "build.sh: $CONTEXT_TAG exists (same build context); tagged $TAG, nothing built"
  exit 0
fi

podman --runtime runc build --format docker --network host \
  --volume "$CERTS:$CERTS:ro" --env "PIP_CERT=$CERTS" \
  --build-arg "BASE_IMAGE=$BASE" -t "$TAG" -t "$CONTEXT_TAG" .
