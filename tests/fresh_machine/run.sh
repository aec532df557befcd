#!/usr/bin/env bash
# Fresh-machine rehearsal: the README's two commands, exactly as README.md writes them, on
# a Debian 12 root made from nothing (debootstrap --variant=minbase, plus git, sudo and
# ca-certificates, as a new user's machine has), with this checkout cloned into it and
# ../shared beside it, as the project is laid out.
#
#   tests/fresh_machine/run.sh [--main-only] [--docker] [--user NAME|root] [--keep] [--dir DIR]
#
#   --main-only   run only the main-job command (what .ci/run does; about 10 minutes)
#   --docker      also build docker/Dockerfile with podman (--isolation=chroot, base image
#                 imported from a second minbase root), then fly the main job inside the
#                 built image's root (podman mount + chroot: containers cannot start here)
#   --user NAME   who runs the main-job command: a user with passwordless sudo, made in the
#                 root (default: labuser), or root. The test command always runs as root
#                 (network namespaces and capture need it).
#   --keep        leave the root (and its mounts undone) in DIR for a look afterwards
#   --dir DIR     where the root is made (default: /var/tmp/vlrr-fresh/run-<pid>)
#
# Asserts: the main job exits 0 and mission_out/result.json says every target was reached
# with no collision; the test command exits 0. Prints how long each part of each command
# took (the command split at its '&&': install, configure, build, run), and writes them to
# DIR/timings.txt. Needs root, debootstrap and the Debian mirror in the host's apt sources.
set -euo pipefail
# debootstrap, chroot and useradd live in sbin; a CI environment may not have it in PATH.
export PATH="/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin:${PATH:-}"

main_only=0 docker=0 keep=0 user=labuser dir=""
while [ $# -gt 0 ]; do
  case "$1" in
    --main-only) main_only=1 ;;
    --docker) docker=1 ;;
    --keep) keep=1 ;;
    --user) user="$2"; shift ;;
    --dir) dir="$2"; shift ;;
    -h|--help) sed -n '2,23p' "$0"; exit 0 ;;
    *) echo "fresh_machine: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[ "$(id -u)" -eq 0 ] || { echo "fresh_machine: must run as root (debootstrap, chroot, mounts)" >&2; exit 2; }
case "$user" in root|[a-z_]*) ;; *) echo "fresh_machine: bad --user '$user'" >&2; exit 2 ;; esac

repo="$(cd "$(dirname "$0")/../.." && pwd)"
shared="$(cd "$repo/../shared" 2>/dev/null && pwd || true)"
[ -n "$shared" ] || { echo "fresh_machine: no ../shared beside $repo" >&2; exit 2; }
[ -n "$dir" ] || dir="/var/tmp/vlrr-fresh/run-$$"
root="$dir/root"
timings="$dir/timings.txt"
mkdir -p "$dir"
: > "$timings"

say() { echo "fresh_machine: $*"; }
stamp() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(stamp)" 'BEGIN { printf "%.1f", b - a }'; }
record() { printf '%-40s %8s s\n' "$1" "$2" | tee -a "$timings"; }

# --- the README's commands, extracted (the first sh block after each bold heading) ---
readme_command() {  # $1: the bold heading's first words, e.g. "Main job"
  awk -v head="**$1**" '
    index($0, head) == 1 { found = 1; next }
    found && /^```sh/ { inblock = 1; next }
    inblock && /^```/ { exit }
    inblock { print; exit }' "$repo/README.md"
}
main_cmd="$(readme_command "Main job")"
test_cmd="$(readme_command "All tests")"
[ -n "$main_cmd" ] && [ -n "$test_cmd" ] || { echo "fresh_machine: README.md has no Main job / All tests commands" >&2; exit 2; }
say "main job:     $main_cmd"
say "test command: $test_cmd"

# --- mounts, undone on every exit path ---
mounted=()
podman_mnt="" ctr=""
undo() {
  set +e
  # Whatever still runs inside the roots (a participant, a discovery server) is ended first.
  for r in "$root" ${podman_mnt:+"$podman_mnt"}; do
    for p in /proc/[0-9]*; do
      [ "$(readlink "$p/root" 2>/dev/null)" = "$r" ] && kill -9 "${p#/proc/}" 2>/dev/null
    done
  done
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do
    umount "${mounted[$i]}" 2>/dev/null || umount -l "${mounted[$i]}" 2>/dev/null
  done
  if [ -n "$podman_mnt" ]; then podman umount --all >/dev/null 2>&1; podman rm -f "$ctr" >/dev/null 2>&1; fi
  if [ "$keep" = 0 ]; then rm -rf --one-file-system "$dir/root" "$dir/base"; fi
}
trap undo EXIT
mount_into() {  # $1: a root; bind-mounts it onto itself (ip netns remounts /) and the API filesystems
  local r="$1"
  mount --bind "$r" "$r"; mounted+=("$r")
  mount -t proc proc "$r/proc"; mounted+=("$r/proc")
  mount --rbind /sys "$r/sys"; mount --make-rslave "$r/sys"; mounted+=("$r/sys")
  mount --bind /dev "$r/dev"; mounted+=("$r/dev")
  mount -t devpts devpts "$r/dev/pts" -o newinstance,ptmxmode=0666 2>/dev/null && mounted+=("$r/dev/pts")
  mount -t tmpfs shm "$r/dev/shm" -o mode=1777; mounted+=("$r/dev/shm")
  mount -t tmpfs run "$r/run" -o mode=0755; mounted+=("$r/run")
  cp /etc/resolv.conf "$r/etc/resolv.conf" 2>/dev/null || true
}

# --- a fresh Debian 12 root ---
copy_apt_sources() {  # the host's Debian sources (only the enabled .sources/.list files)
  local r="$1" any=0
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.sources /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    grep -qE 'debian\.org|debian/?( |$)' "$f" || continue
    mkdir -p "$r$(dirname "$f")"; cp "$f" "$r$f"; any=1
  done
  if [ "$any" = 1 ] && [ ! -f /etc/apt/sources.list ]; then rm -f "$r/etc/apt/sources.list"; fi
}
mirror="$(grep -hoE 'https?://[^ ]*debian\.org/debian/?' /etc/apt/sources.list /etc/apt/sources.list.d/*.sources \
            /etc/apt/sources.list.d/*.list 2>/dev/null | grep -v security | head -1 || true)"
mirror="${mirror:-http://deb.debian.org/debian}"
host_install() {  # $1: a Debian package the rehearsal itself needs on the host
  if [ -z "$(find /var/lib/apt/lists -maxdepth 1 -name '*Packages*' 2>/dev/null | head -1)" ]; then apt-get update -q >/dev/null; fi
  say "installing $1 on the host"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$1" >/dev/null
}
command -v debootstrap >/dev/null || host_install debootstrap

t0=$(stamp)
say "debootstrap --variant=minbase bookworm from $mirror into $root"
debootstrap --variant=minbase --include=git,sudo,ca-certificates bookworm "$root" "$mirror" > "$dir/debootstrap.log" 2>&1 \
  || { tail -20 "$dir/debootstrap.log"; exit 1; }
copy_apt_sources "$root"
record "debootstrap" "$(since "$t0")"

# the checkout (its committed HEAD, as a clone gives it) and ../shared beside it
git clone -q "$repo" "$root/work/main"
cp -r "$shared" "$root/work/shared"
chmod -R a-w "$root/work/shared"
mount_into "$root"

if [ "$user" != root ]; then
  chroot "$root" useradd -m -s /bin/bash "$user"
  echo "$user ALL=(ALL) NOPASSWD:ALL" > "$root/etc/sudoers.d/$user"
  chmod 0440 "$root/etc/sudoers.d/$user"
  chroot "$root" chown -R "$user:$user" /work/main
fi

# Runs a README command in the root, part by part (split at ' && ', stopping at the first
# failure, exactly as the shell would), timing each part. $1: label, $2: user, $3: command.
run_readme() {
  local label="$1" as="$2" cmd="$3" part i=0 rest="$3" t
  while [ -n "$rest" ]; do
    part="${rest%% && *}"
    if [ "$part" = "$rest" ]; then rest=""; else rest="${rest#* && }"; fi
    i=$((i + 1))
    say "[$label $i] $part"
    t=$(stamp)
    if [ "$as" = root ]; then
      chroot "$root" env -i HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
        TERM=dumb bash -c "cd /work/main && $part" > "$dir/$label.$i.log" 2>&1 || {
        record "$label $i (FAILED)" "$(since "$t")"; tail -40 "$dir/$label.$i.log"; return 1; }
    else
      chroot --userspec="$as:$as" "$root" env -i HOME="/home/$as" USER="$as" PATH=/usr/local/bin:/usr/bin:/bin \
        TERM=dumb bash -c "cd /work/main && $part" > "$dir/$label.$i.log" 2>&1 || {
        record "$label $i (FAILED)" "$(since "$t")"; tail -40 "$dir/$label.$i.log"; return 1; }
    fi
    record "$label $i: ${part:0:22}" "$(since "$t")"
  done
}

json_num() {  # $1: key, $2: file -> the number after "key": (nlohmann's dump, compact or indented)
  grep -oE "\"$1\": *-?[0-9.]+" "$2" | head -1 | sed -E 's/.*: *//'
}
check_result() {  # $1: result.json: every target reached, at least one, and no collision
  local reached total collisions
  reached="$(json_num targets_reached "$1")"; total="$(json_num targets_total "$1")"
  collisions="$(json_num collisions "$1")"
  [ -n "$reached" ] && [ -n "$total" ] && [ "$total" -gt 0 ] && [ "$reached" = "$total" ] && [ "$collisions" = 0 ]
}

t_main=$(stamp)
run_readme main "$user" "$main_cmd"
record "main job total (fresh to result)" "$(since "$t_main")"
result="$root/work/main/mission_out/result.json"
[ -f "$result" ] || { say "FAILED: no mission_out/result.json"; exit 1; }
if ! check_result "$result"; then say "FAILED: result.json does not have every target reached without collision:"; cat "$result"; exit 1; fi
say "main job: every target reached, no collision ($(tr -d '\n ' < "$result" | head -c 300))"

if [ "$main_only" = 0 ]; then
  t_test=$(stamp)
  run_readme test root "$test_cmd"
  record "test command total" "$(since "$t_test")"
  grep -E "tests passed|tests failed" "$dir/test.$(grep -o ' && ' <<< "$test_cmd" | wc -l | awk '{print $1 + 1}').log" || true
fi

if [ "$docker" = 1 ]; then
  command -v podman >/dev/null || host_install podman
  t=$(stamp)
  debootstrap --variant=minbase bookworm "$dir/base" "$mirror" > "$dir/debootstrap-base.log" 2>&1
  copy_apt_sources "$dir/base"
  tar -C "$dir/base" -c . | podman import - debian:12 > /dev/null
  record "docker: base image (debootstrap + import)" "$(since "$t")"
  t=$(stamp)
  (cd "$root/work/main" && podman build --isolation=chroot --network host -f docker/Dockerfile -t vlrr . ) \
    > "$dir/docker-build.log" 2>&1 || { tail -40 "$dir/docker-build.log"; say "FAILED: docker/Dockerfile does not build"; exit 1; }
  record "docker: podman build" "$(since "$t")"
  ctr="$(podman create vlrr)"
  podman_mnt="$(podman mount "$ctr")"
  mount_into "$podman_mnt"
  cp -r "$shared" "$podman_mnt/opt/shared"
  t=$(stamp)
  chroot "$podman_mnt" env -i HOME=/root PATH=/opt/vlrr/build/bin:/usr/sbin:/usr/bin:/sbin:/bin VLRR_SOURCE_DIR=/opt/vlrr \
    bash -c "cd /opt/vlrr && vlrr mission run --scene scenes/scene1.yaml --out /tmp/mission_out" > "$dir/docker-mission.log" 2>&1 \
    || { tail -30 "$dir/docker-mission.log"; say "FAILED: the main job in the image"; exit 1; }
  record "docker: main job in the image" "$(since "$t")"
  check_result "$podman_mnt/tmp/mission_out/result.json" || { say "FAILED: image flight result"; exit 1; }
  say "docker: the image flies the main job"
fi

say "PASSED (timings in $timings)"
