#!/bin/bash
# ctest: the stack's ROS 2 message definitions judged by Foxglove's own libraries
# (tests/npm/rosmsg_decode.mjs). The npm packages are installed by the test command
# (docker/install-deps.sh --test runs `npm ci` here, pinned by package-lock.json).
#   run_rosmsg.sh VLRR_CLI WORK_DIR
set -euo pipefail
vlrr="$1"
work="$2"
here="$(cd "$(dirname "$0")" && pwd)"
for p in @foxglove/rosmsg @foxglove/rosmsg2-serialization; do
  if [ ! -d "$here/node_modules/$p" ]; then
    echo "run_rosmsg.sh: $here/node_modules/$p is missing: run bash docker/install-deps.sh --test" >&2
    exit 1
  fi
done
command -v node >/dev/null || { echo "run_rosmsg.sh: node is not installed (docker/install-deps.sh --test)" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
"$vlrr" msgs export --out "$work/export"
"$vlrr" msgs samples --out "$work/samples"
node "$here/rosmsg_decode.mjs" "$work/export" "$work/samples" "$here/../../ros2/vlrr_msgs/package.xml"
