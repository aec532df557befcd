#!/usr/bin/env bash
# Installs, from Debian 12's own packages, exactly what the VLRR stack needs to build,
# run and test, and nothing already present. Idempotent: a second run installs nothing.
# Used by the README's two commands, by .ci/run and by docker/Dockerfile.
#
#   docker/install-deps.sh          what the main job needs to build and run (no test package)
#   docker/install-deps.sh --test   also what the test suite needs (GoogleTest, Benchmark,
#                                   cross-vendor peer, capture, fuzzing, namespaces, node,
#                                   ROS 2's interface tooling for the vlrr_msgs build test)
set -euo pipefail

want_test=0
for arg in "$@"; do
  case "$arg" in
    --test) want_test=1 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) echo "install-deps.sh: unknown argument '$arg' (use --test or nothing)" >&2; exit 2 ;;
  esac
done

packages=(
  # toolchain
  build-essential cmake pkg-config ninja-build
  # Fast DDS, its code generator and the Java runtime the generator needs
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless
  # numerics
  libeigen3-dev coinor-libipopt-dev libsundials-dev
  # perception and plots
  libopencv-dev
  # config, CLI, logs, storage
  libyaml-cpp-dev libtinyxml2-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libsqlite3-dev libcurl4-openssl-dev
  # MCAP bags: CRC-32, zstd and lz4 chunks
  zlib1g-dev libzstd-dev liblz4-dev
  # the Foxglove WebSocket bridge (header-only)
  libwebsocketpp-dev libasio-dev
  # DDS-Security keystores (libcrypto)
  libssl-dev
  # process tools the launcher uses
  procps
)
# Only the test command (--test): nothing of the main job needs these, and configure asks for
# every one of them with -DVLRR_TESTS=ON. node and npm (the npm clients that judge our
# output) are checked as commands: Debian's nodejs/npm or a newer node from elsewhere.
if [ "$want_test" = 1 ]; then
  packages+=(libgtest-dev libgmock-dev libbenchmark-dev
    cyclonedds-dev cyclonedds-tools tshark clang libclang-rt-14-dev openssl nftables
    iptables iproute2 libnetfilter-queue-dev iputils-ping
    ament-cmake rosidl-cmake rosidl-generator-c-cpp librosidl-runtime-c-cpp-dev librosidl-typesupport-introspection-c-cpp-dev)
  command -v node >/dev/null 2>&1 || packages+=(nodejs)
  command -v npm >/dev/null 2>&1 || packages+=(npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# The npm clients that judge the stack's output (tests/npm), pinned by its package-lock.json;
# only for the test command. Installed again only when the lock file changed.
install_npm_clients() {
  [ "$want_test" = 1 ] || return 0
  local dir
  dir="$(cd "$(dirname "$0")/.." && pwd)/tests/npm"
  if [ -f "$dir/node_modules/.vlrr-lock" ] && cmp -s "$dir/package-lock.json" "$dir/node_modules/.vlrr-lock"; then
    echo "install-deps: npm clients present (tests/npm)"
    return 0
  fi
  echo "install-deps: npm ci in tests/npm"
  npm ci --prefix "$dir" --no-audit --no-fund --loglevel=error
  cp "$dir/package-lock.json" "$dir/node_modules/.vlrr-lock"
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  install_npm_clients
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
# tshark asks whether non-root users may capture; answer for it.
echo "wireshark-common wireshark-common/install-setuid boolean false" | $SUDO debconf-set-selections 2>/dev/null || true
# Refresh the package lists only when they are missing or older than a day.
if [ -z "$(find /var/lib/apt/lists -maxdepth 1 -name '*Packages*' -mtime -1 2>/dev/null | head -1)" ]; then
  $SUDO apt-get update -q
fi
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
install_npm_clients
