#!/bin/bash
# ctest: ros2/vlrr_msgs built by ROS 2's own interface tooling as Debian 12 ships it
# (ament_cmake, rosidl_cmake's rosidl_generate_interfaces, the C and C++ generators and the
# introspection type supports; docker/install-deps.sh --test installs them), then a program
# compiled against the generated C++ types lists every field through introspection, and each
# type's list must equal the .msg text the stack generates from idl/ (`vlrr msgs show`).
#   run.sh VLRR_CLI WORK_DIR SOURCE_DIR
# Debian has the tooling but not ROS 2's message packages, so the ones vlrr_msgs depends on
# (builtin_interfaces, std_msgs, geometry_msgs, sensor_msgs: the types idl/ holds of them) are
# built first the same way from `vlrr msgs export`; `rosidl_default_generators` and
# `rosidl_default_runtime` (ROS 2 metapackages, not in Debian) are two-line CMake shims here
# naming the generators that are.
set -euo pipefail
vlrr="$1"
ws="$2"
src="$3"
here="$(cd "$(dirname "$0")" && pwd)"
# ament's CMake runs Python helpers that need Debian's python3 (ament_package, catkin_pkg).
export PATH=/usr/bin:$PATH
py=/usr/bin/python3
rm -rf "$ws"
mkdir -p "$ws"/src "$ws"/shim/share/rosidl_default_generators/cmake "$ws"/shim/share/rosidl_default_runtime/cmake
cat > "$ws"/shim/share/rosidl_default_generators/cmake/rosidl_default_generatorsConfig.cmake <<'CMAKE'
foreach(p rosidl_cmake rosidl_generator_c rosidl_generator_cpp rosidl_typesupport_introspection_c rosidl_typesupport_introspection_cpp)
  find_package(${p} REQUIRED)
endforeach()
CMAKE
cat > "$ws"/shim/share/rosidl_default_runtime/cmake/rosidl_default_runtimeConfig.cmake <<'CMAKE'
foreach(p rosidl_runtime_c rosidl_runtime_cpp rosidl_typesupport_introspection_c rosidl_typesupport_introspection_cpp)
  find_package(${p} REQUIRED)
endforeach()
CMAKE
prefix="$ws/install;$ws/shim"

build() {  # build PACKAGE_DIR: configure, build, install into $ws/install
  local name
  name="$(basename "$1")"
  cmake -S "$1" -B "$ws/build/$name" -DCMAKE_INSTALL_PREFIX="$ws/install" -DCMAKE_PREFIX_PATH="$prefix" \
        -DPython3_EXECUTABLE=$py -DVLRR_CLI="$vlrr" -DBUILD_TESTING=OFF > "$ws/$name.configure.log" 2>&1 ||
    { cat "$ws/$name.configure.log"; echo "run.sh: configuring $name failed" >&2; exit 1; }
  cmake --build "$ws/build/$name" -j2 > "$ws/$name.build.log" 2>&1 ||
    { tail -40 "$ws/$name.build.log"; echo "run.sh: building $name failed" >&2; exit 1; }
  cmake --install "$ws/build/$name" > /dev/null
  echo "run.sh: built $name"
}

# A dependency package of the types idl/ holds: PACKAGE DEP...
dependency() {
  local pkg="$1"
  shift
  local dir="$ws/src/$pkg"
  mkdir -p "$dir"
  "$vlrr" msgs export --out "$dir" --package "$pkg" > /dev/null
  {
    echo '<?xml version="1.0"?>'
    echo '<package format="3">'
    echo "  <name>$pkg</name><version>0.0.0</version><description>the types idl/ holds of $pkg</description>"
    echo '  <maintainer email="vlrr@example.com">vlrr</maintainer><license>Apache-2.0</license>'
    echo '  <buildtool_depend>ament_cmake</buildtool_depend><buildtool_depend>rosidl_default_generators</buildtool_depend>'
    for d in "$@"; do echo "  <depend>$d</depend>"; done
    echo '  <exec_depend>rosidl_default_runtime</exec_depend><member_of_group>rosidl_interface_packages</member_of_group>'
    echo '  <export><build_type>ament_cmake</build_type></export>'
    echo '</package>'
  } > "$dir/package.xml"
  {
    echo 'cmake_minimum_required(VERSION 3.8)'
    echo "project($pkg)"
    echo 'find_package(ament_cmake REQUIRED)'
    echo 'find_package(rosidl_default_generators REQUIRED)'
    for d in "$@"; do echo "find_package($d REQUIRED)"; done
    echo 'file(GLOB msgs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg)'
    if [ $# -gt 0 ]; then
      echo "rosidl_generate_interfaces(\${PROJECT_NAME} \${msgs} DEPENDENCIES $*)"
    else
      echo 'rosidl_generate_interfaces(${PROJECT_NAME} ${msgs})'
    fi
    echo 'ament_export_dependencies(rosidl_default_runtime)'
    echo 'ament_package()'
  } > "$dir/CMakeLists.txt"
  build "$dir"
}

dependency builtin_interfaces
dependency std_msgs builtin_interfaces
dependency geometry_msgs builtin_interfaces std_msgs
dependency sensor_msgs builtin_interfaces std_msgs geometry_msgs
# The package as a ROS 2 user builds it: the repository's own folder, unchanged.
cp -r "$src/ros2/vlrr_msgs" "$ws/src/vlrr_msgs"
build "$ws/src/vlrr_msgs"

# A program against the generated C++ types: every field, through introspection; the types
# are those `vlrr msgs export` wrote (header names in rosidl's snake case).
mkdir -p "$ws/introspect"
cp "$here/introspect.cpp" "$ws/introspect/"
: > "$ws/introspect/types_includes.inc"
: > "$ws/introspect/types_calls.inc"
for f in "$ws/build/vlrr_msgs/from_idl/msg/"*.msg; do
  t="$(basename "$f" .msg)"
  snake="$(echo "$t" | sed -E 's/([a-z0-9])([A-Z])/\1_\2/g; s/([A-Z])([A-Z][a-z])/\1_\2/g' | tr 'A-Z' 'a-z')"
  echo "#include <vlrr_msgs/msg/detail/${snake}__rosidl_typesupport_introspection_cpp.hpp>" >> "$ws/introspect/types_includes.inc"
  echo "#include <vlrr_msgs/msg/${snake}.hpp>" >> "$ws/introspect/types_includes.inc"
  echo "list(\"$t\", ROSIDL_TYPESUPPORT_INTERFACE__MESSAGE_SYMBOL_NAME(rosidl_typesupport_introspection_cpp, vlrr_msgs, msg, $t)()," \
       "vlrr_msgs::msg::$t{});" >> "$ws/introspect/types_calls.inc"
done
cat > "$ws/introspect/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.8)
project(introspect CXX)
find_package(vlrr_msgs REQUIRED)
find_package(rosidl_typesupport_introspection_cpp REQUIRED)
add_executable(introspect introspect.cpp)
target_link_libraries(introspect ${vlrr_msgs_TARGETS} vlrr_msgs::vlrr_msgs__rosidl_typesupport_introspection_cpp)
target_compile_features(introspect PRIVATE cxx_std_17)
CMAKE
cmake -S "$ws/introspect" -B "$ws/build/introspect" -DCMAKE_PREFIX_PATH="$prefix" -DPython3_EXECUTABLE=$py \
      > "$ws/introspect.configure.log" 2>&1 || { cat "$ws/introspect.configure.log"; exit 1; }
cmake --build "$ws/build/introspect" > "$ws/introspect.build.log" 2>&1 || { tail -40 "$ws/introspect.build.log"; exit 1; }
export LD_LIBRARY_PATH="$ws/install/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
"$ws/build/introspect/introspect" > "$ws/introspected.txt"

# Each type's fields against the .msg text generated from idl/ (constants and comments aside).
status=0
if grep -q '^SIZE_MISMATCH' "$ws/introspected.txt"; then
  echo "run.sh: a generated C++ type's size differs from its introspection:" >&2
  grep -B50 '^SIZE_MISMATCH' "$ws/introspected.txt" >&2
  status=1
fi
types=$(grep '^TYPE ' "$ws/introspected.txt" | cut -d' ' -f2)
[ -n "$types" ] || { echo "run.sh: the program listed no type" >&2; exit 1; }
for t in $types; do
  want="$("$vlrr" msgs show "vlrr_msgs/msg/$t" | sed 's/#.*//' | grep -v '=' | awk 'NF {print $1, $2}')"
  got="$(awk -v t="$t" '$1 == "TYPE" {on = ($2 == t); next} $1 == "SIZE_MISMATCH" {next} on && NF {print $1, $2}' "$ws/introspected.txt")"
  if [ "$want" != "$got" ]; then
    echo "run.sh: vlrr_msgs/msg/$t differs between idl/ and the rosidl-generated C++ type:" >&2
    diff <(echo "$want") <(echo "$got") >&2 || true
    status=1
  else
    echo "run.sh: vlrr_msgs/msg/$t: $(echo "$got" | wc -l) fields as in idl/"
  fi
done
n_idl=$("$vlrr" msgs export --out "$ws/count" --package vlrr_msgs 2>&1 | grep -o '^vlrr msgs export: [0-9]*' | grep -o '[0-9]*$' || true)
n_got=$(echo "$types" | wc -w)
if [ -n "$n_idl" ] && [ "$n_idl" != "$n_got" ]; then
  echo "run.sh: idl/ has $n_idl vlrr_msgs types, the program listed $n_got" >&2
  status=1
fi
exit $status
