#!/usr/bin/env bash
# texgraph as an installed library and a Debian package, as another project sees it:
# `cmake --install` into a temporary prefix, samples/embed configured and built against it
# with find_package(texgraph), run, and its image compared with the installed command's bake
# of the same graph; then `cpack -G DEB`, the package's files and dependencies, and its
# texgraph run from the unpacked tree.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

fail() { echo "install_test: FAILED: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$work/prefix" > "$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
for f in bin/texgraph include/texgraph/texgraph.hpp include/texgraph/graph/program.hpp \
         include/texgraph/noise/perlin.hpp lib/libtexgraph_graph.a lib/cmake/texgraph/texgraphConfig.cmake; do
  [ -e "$work/prefix/$f" ] || fail "the install has no $f"
done

generator=()
command -v ninja > /dev/null && generator=(-G Ninja)
cmake -S "$src/samples/embed" -B "$work/embed" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "configuring samples/embed"; }
cmake --build "$work/embed" > "$work/build.log" 2>&1 || { cat "$work/build.log"; fail "building samples/embed"; }

"$work/embed/embed" "$src/samples/marble.json" "$work/embed.png" seed=3 > "$work/run.log" 2>&1 || { cat "$work/run.log"; fail "running embed"; }
grep -q "^output albedo (color, srgb)" "$work/run.log" || { cat "$work/run.log"; fail "embed did not list the albedo output"; }
"$work/prefix/bin/texgraph" bake "$src/samples/marble.json" --size 128 --output albedo --set seed=3 -q -o "$work/cli.png"
idiff -fail 0 "$work/embed.png" "$work/cli.png" > "$work/idiff.log" 2>&1 || { cat "$work/idiff.log"; fail "embed's image differs from texgraph bake's"; }

# A graph error reaches the program as the located message the command prints.
printf '{"texgraph": 1, "nodes": {"n": {"type": "perlin", "octaves": 3}}, "outputs": {"h": "n"}}\n' > "$work/bad.json"
if "$work/embed/embed" "$work/bad.json" "$work/bad.png" > "$work/bad.log" 2>&1; then fail "embed accepted a bad graph"; fi
grep -q "bad.json:1:51: error: node 'n' (perlin): field 'octaves' is not a field of 'perlin'" "$work/bad.log" || { cat "$work/bad.log"; fail "no located error"; }

# The Debian package.
(cd "$build" && cpack -G DEB -B "$work/deb" > "$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; fail "cpack -G DEB"; }
deb=$(ls "$work"/deb/texgraph_*.deb)
dpkg-deb -c "$deb" > "$work/deb.list"
grep -q "\./usr/bin/texgraph$" "$work/deb.list" || fail "the package has no /usr/bin/texgraph"
depends=$(dpkg-deb -f "$deb" Depends)
case "$depends" in *libopenimageio*) ;; *) fail "the package's Depends lacks OpenImageIO: $depends" ;; esac
dpkg-deb -x "$deb" "$work/root"
PATH="$work/root/usr/bin:$PATH" texgraph --version > "$work/version.txt" || fail "the packaged texgraph does not run"
grep -q "^texgraph " "$work/version.txt" || fail "the packaged texgraph printed: $(cat "$work/version.txt")"
# The command's image I/O module (cli/io_module.hpp), where the packaged command looks for it.
if [ -e "$build/texgraph-io.so" ]; then
  grep -q "\./usr/lib/texgraph/texgraph-io.so$" "$work/deb.list" || fail "the package has no /usr/lib/texgraph/texgraph-io.so"
  "$work/root/usr/bin/texgraph" bake "$src/samples/marble.json" --size 16 -q -o "$work/deb.png" > "$work/deb-bake.log" 2>&1 ||
    { cat "$work/deb-bake.log"; fail "the packaged texgraph cannot bake"; }
fi
echo "install_test: ok ($(basename "$deb"); Depends: $depends)"
