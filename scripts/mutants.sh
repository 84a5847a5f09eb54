#!/usr/bin/env bash
# Mutation testing of the model core and the FMI layer with cargo-mutants.
#
# Installs cargo-mutants (pinned below, from crates.io) into target/tools on first use (its build
# directory is target/tools-build-mutants), then mutates every function of each file of the
# chosen set, one cargo-mutants run per file, and runs the tests of the damper's crate against
# each mutant (`cargo test -p hydraulic-damper`: the unit tests of fmu-src/src and
# fmu-src/tests/*.rs; for a file of the FMI layer, crate fmi-layer, also the layer's own unit
# tests: its tests that need a model run with the damper in fmu-src/src/layer_tests/; see
# `tests` below: the unit tests only, except for the instances).
#
# Usage: scripts/mutants.sh [SET|FILE ...] [-- extra cargo-mutants arguments, e.g. --list]
#   SET: physics  fmu-src/src/model/damper/physics.rs
#        model    the model core: fmu-src/src/model/damper/mod.rs, and fmi-layer/src/model/mod.rs,
#                 model/table.rs (the Model trait, the table types)
#        machine  the state machines: fmi-layer/src/fmi2/machine.rs, fmi3/machine.rs
#        layer    the rest of the FMI layer: fmi-layer/src/fmi2/instance/*.rs (the instance,
#                 split by concern), state.rs, uri.rs, fmi3/instance.rs
#        all      all of the above (the default)
#   FILE: any file of fmu-src/src or fmi-layer/src (e.g. fmi-layer/src/fmi2/state.rs).
# The ffi.rs files (the export_fmi2!/export_fmi3! macros) and the C-ABI core ffi_core.rs are
# not mutated: cargo-mutants does not mutate the bodies of macro_rules! definitions (it lists
# no mutant in them), and what they and the core do is tested only through the built cdylib
# (tests/rust, tests/python; docs/mutants.md).
#
# --in-place (the default here): cargo-mutants applies each mutant to this work tree and
# reverts it, reusing the tree's incremental build in target/ (one mutant then costs an
# incremental rebuild of the crate, about a second); without it cargo-mutants copies the tree
# into a temporary directory and builds every dependency there again, once per file. Do not
# edit fmu-src or fmi-layer while it runs (an edit would be tested as part of a mutant). If a
# run is killed hard, the script restores the mutated file from the copy it saved before the run.
# HD_MUTANTS_COPY=1 runs in a copy instead (slower; the work tree may be edited meanwhile).
#
# The importer tests of tests/rust (crate hydraulic-damper-tests) are not run per mutant: they
# load the packaged FMU, which each mutant would have to rebuild in release mode first
# (`cargo run -p build-fmu --release`, ~1 min per mutant, docs/mutants.md), and they exercise
# the same functions the crate's own tests call.
#
# Output: target/mutants/<file>/mutants.out/ per file (caught.txt, missed.txt, timeout.txt,
# unviable.txt, outcomes.json); a summary per file (counts, wall time, every missed mutant)
# with the date and commit is printed and written to target/mutants/summary.md, which
# docs/mutants.md records.
# Exit status: 0 when no mutant is missed or timed out in any file, 2 otherwise (1: the tool
# failed, e.g. the unmutated tests fail).
#
# Not in CI (scripts/test.sh): about 1400 mutants, one incremental rebuild each
# (docs/mutants.md: how long).
set -euo pipefail
cd "$(dirname "$0")/.."
version=27.1.0
tools=target/tools
bin=$tools/bin/cargo-mutants

src=fmu-src/src
layer=fmi-layer/src
set_physics=($src/model/damper/physics.rs)
set_model=($src/model/damper/mod.rs $layer/model/mod.rs $layer/model/table.rs)
set_machine=($layer/fmi2/machine.rs $layer/fmi3/machine.rs)
set_layer=($layer/fmi2/instance/*.rs $layer/fmi2/state.rs $layer/fmi2/uri.rs $layer/fmi3/instance.rs)

files=()
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --) shift; extra=("$@"); break ;;
    physics) files+=("${set_physics[@]}") ;;
    model) files+=("${set_model[@]}") ;;
    machine) files+=("${set_machine[@]}") ;;
    layer) files+=("${set_layer[@]}") ;;
    all) files+=("${set_physics[@]}" "${set_model[@]}" "${set_machine[@]}" "${set_layer[@]}") ;;
    -*) extra=("$@"); break ;;
    *)
      [ -f "$1" ] || { echo "mutants.sh: no file or set '$1' (physics, model, machine, layer, all)" >&2; exit 1; }
      files+=("$1") ;;
  esac
  shift
done
[ ${#files[@]} -gt 0 ] || files=("${set_physics[@]}" "${set_model[@]}" "${set_machine[@]}" "${set_layer[@]}")

# (not `... | grep -q`: under pipefail grep's early exit fails the pipe)
have=$("$bin" mutants --version 2>/dev/null || true)
if [ "$have" != "cargo-mutants $version" ]; then
  echo "mutants.sh: installing cargo-mutants $version into $tools"
  CARGO_TARGET_DIR=target/tools-build-mutants cargo install cargo-mutants --version "$version" --locked --root "$tools"
fi

listing=0
case " ${extra[*]:-} " in *" --list "*) listing=1 ;; esac
mode=(--in-place)
[ "${HD_MUTANTS_COPY:-0}" = 1 ] && mode=()

out=target/mutants
mkdir -p "$out"
commit="$(git rev-parse --short HEAD)$(git diff --quiet -- fmu-src fmi-layer || echo ' (fmu-src or fmi-layer modified)')"
where=$([ ${#mode[@]} -gt 0 ] && echo "in place" || echo "in a copy")
worst=0
count() { if [ -s "$1" ]; then grep -c . "$1"; else echo 0; fi; }
for f in "${files[@]}"; do
  # The file's crate; a file of the layer is tested by the layer's tests and the damper's.
  case "$f" in
    "$layer"/*) rel=${f#"$layer"/}; packages=(--package fmi-layer --test-package=fmi-layer,hydraulic-damper) ;;
    *) rel=${f#"$src"/}; packages=(--package hydraulic-damper) ;;
  esac
  slug=$(echo "$rel" | tr '/' '_')
  dir=$out/$slug
  mkdir -p "$dir"
  backup=$dir/original.rs
  cp "$f" "$backup"
  t0=$(date +%s)
  set +e
  # --timeout-multiplier 3: a mutant whose tests run 3x as long as the unmutated tests (an
  # endless loop, e.g. in the kink search) is stopped and counted as a timeout.
  # The tests per mutant: the crate's unit tests (`--lib`: one incremental compile of the crate
  # in test mode per mutant) for the model core, the state machines and the framing, which they
  # test directly; for the instances also fmu-src/tests/*.rs (the counting-allocator check of
  # the hot paths, FMU-state handles through the C ABI), which costs a second compile of the
  # library and two links per mutant.
  case "$f" in
    */instance.rs | */fmi2/instance/*.rs) tests=() ;;
    *) tests=(--cargo-test-arg=--lib) ;;
  esac
  "$bin" mutants "${packages[@]}" --file "$f" --output "$dir" "${mode[@]}" \
    ${tests[@]+"${tests[@]}"} --timeout-multiplier 3 --no-shuffle ${extra[@]+"${extra[@]}"}
  rc=$?
  set -e
  t1=$(date +%s)
  if ! cmp -s "$f" "$backup"; then
    echo "mutants.sh: $f was left mutated; restored from $backup" >&2
    cp "$backup" "$f"
  fi
  [ "$listing" = 1 ] && continue
  [ "$rc" -gt "$worst" ] && worst=$rc
  m=$dir/mutants.out
  {
    echo "- \`$f\`: caught $(count "$m/caught.txt"), missed $(count "$m/missed.txt"), timeout $(count "$m/timeout.txt"), unviable $(count "$m/unviable.txt"); $((t1 - t0)) s; $(date -u +%Y-%m-%d), commit $commit, $where (exit $rc)"
    if [ -s "$m/missed.txt" ]; then
      sed 's/^/    missed: /' "$m/missed.txt"
    fi
    if [ -s "$m/timeout.txt" ]; then
      sed 's/^/    timeout: /' "$m/timeout.txt"
    fi
  } | tee "$dir/summary.md"
done
[ "$listing" = 1 ] && exit 0

# The summary of every file run so far (each line has its own date and commit), in set order.
{
  echo "cargo-mutants $version on $(nproc) cores, per file:"
  echo
  for f in "${set_physics[@]}" "${set_model[@]}" "${set_machine[@]}" "${set_layer[@]}"; do
    s=$out/$(echo "${f#"$src"/}" | tr '/' '_')/summary.md
    [ -f "$s" ] && cat "$s"
  done
} >"$out/summary.md"
echo
echo "summary: $out/summary.md"
case "$worst" in 0) exit 0 ;; 2 | 3) exit 2 ;; *) exit 1 ;; esac
