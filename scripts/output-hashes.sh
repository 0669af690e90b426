#!/usr/bin/env bash
# The output-hash check: meshes the regression cases with build/rdmesh and compares the
# SHA-256 of each output file with tests/regression/output_hashes.txt. A change meant to
# leave outputs alone must pass it; a change meant to move them says so in its commit and
# rewrites the list with --update.
#
# The cases: the side-by-side benchmark's 22 (11 shared meshes at 1% and 0.5% of the
# diagonal, facet distance 0.1%, --no-features), three of them with the default features
# (smooth: the same bytes), bones in --solid mode, six CAD parts and open surfaces with
# features (their .mesh, patches and curves included), the four analytic surfaces, and three
# random certified surfaces (`rdmesh sample`, the property tests' generator). Every
# mesh case runs with one thread and with two, and both must give the listed bytes (the
# output does not depend on the thread count). About 2 minutes on 2 cores.
#
# Usage: scripts/output-hashes.sh [--update] [--build DIR] [--only NAME_SUBSTRING]
set -euo pipefail
cd "$(dirname "$0")/.."
build=build
update=no
only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --update) update=yes ;;
    --build) build="$2"; shift ;;
    --only) only="$2"; shift ;;
    *) echo "output-hashes: unknown argument '$1'" >&2; exit 1 ;;
  esac
  shift
done
rdmesh="$build/rdmesh"
list=tests/regression/output_hashes.txt
meshes="${RDMESH_MESHES_DIR:-../shared/meshes}"
[ -x "$rdmesh" ] || { echo "output-hashes: $rdmesh is not built" >&2; exit 1; }
[ -d "$meshes" ] || { echo "output-hashes: no meshes at $meshes (set RDMESH_MESHES_DIR)" >&2; exit 1; }

# name|command arguments (the output path and --threads are added)
cases=()
for m in anchor pinion cube-meshed sphere966 handle hand blobby elephant knot1 femur fandisk; do
  for e in 0.01 0.005; do
    cases+=("$m-$e|mesh $meshes/$m.off --size $e --relative --distance 0.001 --no-features")
  done
done
# Smooth closed inputs (no edge turning by more than the 60-degree default; handle and
# elephant have such edges): the default features
# give the bytes of --no-features.
for m in sphere966 blobby knot1; do
  cases+=("$m-0.01-default|mesh $meshes/$m.off --size 0.01 --relative --distance 0.001")
done
cases+=("bones-solid|mesh $meshes/bones.off --solid")
# Features (the default): CAD parts and open surfaces, written as Medit .mesh so that the
# patches and curves are hashed too.
for m in cube-meshed fandisk pinion u mesh_with_border mushroom; do
  cases+=("$m-features-0.01|mesh $meshes/$m.off --size 0.01 --relative|mesh")
done
for s in torus sphere ellipsoid two-spheres; do
  cases+=("implicit-$s|mesh --implicit $s")
done
for seed in 1 2 3; do
  cases+=("sample-$seed|sample --genus 2 --components 3 --seed $seed")
done

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
declare -A want
if [ -f "$list" ]; then
  while read -r hash name; do
    [ -n "$name" ] && want["$name"]="$hash"
  done < "$list"
fi

failed=0
new=()
for c in "${cases[@]}"; do
  name="${c%%|*}"
  args="${c#*|}"
  ext=off
  if [[ "$args" == *"|"* ]]; then ext="${args##*|}"; args="${args%|*}"; fi
  [ -n "$only" ] && [[ "$name" != *"$only"* ]] && continue
  threads_list="1 2"
  [[ "$args" == sample* ]] && threads_list="0"   # `sample` has no --threads
  hashes=()
  for t in $threads_list; do
    out="$tmp/$name-$t.$ext"
    extra=(-q -o "$out")
    [ "$t" != 0 ] && extra+=(--threads "$t")
    # shellcheck disable=SC2086
    if ! "$rdmesh" $args "${extra[@]}" > "$tmp/log" 2>&1; then
      code=$?
      # exit 5 (not converged) still writes the mesh; anything else is a failure
      if [ ! -f "$out" ]; then
        echo "FAIL $name (threads $t): rdmesh exited $code without output"; cat "$tmp/log"
        failed=1; continue
      fi
    fi
    hashes+=("$(sha256sum "$out" | cut -d' ' -f1)")
  done
  [ ${#hashes[@]} -eq 0 ] && continue
  h="${hashes[0]}"
  for x in "${hashes[@]}"; do
    if [ "$x" != "$h" ]; then
      echo "FAIL $name: the output differs between one and two threads"; failed=1
    fi
  done
  if [[ "$name" == *-default ]]; then
    # must give the bytes of the same case with --no-features (checked, not listed)
    base="${name%-default}"
    ref="${want[$base]:-}"
    for n in "${new[@]}"; do [[ "$n" == *"  $base" ]] && ref="${n%%  *}"; done
    if [ "$h" != "$ref" ]; then
      echo "FAIL $name: differs from $base (--no-features): ${h:0:12} vs ${ref:0:12}"; failed=1
    else
      echo "ok   $name (= $base)"
    fi
    continue
  fi
  new+=("$h  $name")
  if [ "$update" = no ]; then
    if [ -z "${want[$name]:-}" ]; then
      echo "FAIL $name: not in $list (run with --update)"; failed=1
    elif [ "${want[$name]}" != "$h" ]; then
      echo "FAIL $name: output changed (${want[$name]:0:12} -> ${h:0:12})"; failed=1
    else
      echo "ok   $name"
    fi
  else
    echo "     $name ${h:0:12}"
  fi
done

if [ "$update" = yes ]; then
  if [ -n "$only" ] && [ -f "$list" ]; then
    # keep the other cases' hashes
    for n in "${!want[@]}"; do
      printf '%s\n' "${new[@]}" | grep -q "  $n\$" || new+=("${want[$n]}  $n")
    done
  fi
  printf '%s\n' "${new[@]}" | sort -k2 > "$list"
  echo "output-hashes: wrote $list (${#new[@]} cases)"
  exit "$failed"
fi
if [ "$failed" -ne 0 ]; then
  echo "output-hashes: outputs differ from $list"
  exit 1
fi
echo "output-hashes: every output matches $list"
