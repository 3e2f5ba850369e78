#!/usr/bin/env bash
# glview-cmp.sh — runs two builds' pano-glview on the same models and lights and cmps what they
# write: a refactor of the GL passes must leave every image byte-identical.
#
#   scripts/glview-cmp.sh OLD_BIN NEW_BIN WORK OUT...
#
# OUT: a scene's Makefile.assets output (out/attic). Models compared, where OUT has them: pack/
# and fit/ (SH: modern path with the near-field and the seed point model, seed path with
# OUT/ycube), sweep/pack-*-cpca-*/ (directional from the buffer and by lookups) and
# sweep/{fit,pack-*}-vis-*/; SKIP (a regex) leaves out the models it matches. Lights: the
# held-out lights (OUT/bake/heldout/heldout.json) and, per held-out point light, a spot light,
# an inverse-falloff light with a range and a no-falloff light at its position. Per model: a
# --screenshot EXR of each light (LIGHTS=some: of two directional, the first and last point,
# two spot, one inverse and one no-falloff light), the --sum of all, the first light's --sum with
# an --env (modern path), the --verify lines (errors against OUT/relight) of the held-out
# lights, and each run's stdout and failure (exit code and message). Files go to
# WORK/{old,new}/<scene>/<model>/ (REUSE_OLD=1: the old build's files already there are kept);
# exits 1 when any pair differs (listed on stdout).
set -euo pipefail
[[ $# -ge 4 ]] || { sed -n '2,18p' "$0"; exit 1; }
OLD=$1 NEW=$2 WORK=$3
shift 3
mkdir -p "$WORK"

lights_for() {  # OUT SCENE_WORK SOME: writes lights.json (all), light-NN.json (one each)
  python3 - "$1/bake/heldout/heldout.json" "$2" "$3" <<'EOF'
import json, sys
src, work, some = sys.argv[1], sys.argv[2], sys.argv[3] == "some"
held = json.load(open(src))["lights"]
extra = []
for l in held:
    if l["type"] != "point":
        continue
    extra.append(dict(l, type="spot", spot_direction=[0.2, -1.0, 0.1], inner_cone_angle=0.3,
                      outer_cone_angle=0.9, range=8.0))
    extra.append(dict(l, falloff="inverse", range=5.0))
    extra.append(dict(l, falloff="none", intensity=0.05))
lights = held + extra
json.dump({"lights": lights}, open(f"{work}/lights.json", "w"))
json.dump({"lights": held}, open(f"{work}/heldout.json", "w"))
keep = range(len(lights))
if some:
    dirs = [i for i, l in enumerate(held) if l["type"] == "directional"]
    points = [i for i, l in enumerate(held) if l["type"] == "point"]
    n = len(held)
    keep = dirs[:2] + points[:1] + points[-1:]
    if extra:
        keep += [n, n + 1, n + 2, len(lights) - 3]  # spot, inverse, none; the last spot
for i in sorted(set(keep)):
    json.dump({"lights": [lights[i]]}, open(f"{work}/light-{i:02d}.json", "w"))
EOF
}

# glview BIN DEST NAME ARGS...: one pano-glview run writing DEST/NAME.*; a failure is kept as
# DEST/NAME.fail (its exit code and message), compared like the images.
glview() {
  local bin=$1 dest=$2 name=$3
  shift 3
  "$bin/pano-glview" "$@" -q > "$dest/$name.jsonl" 2> "$dest/$name.err" ||
    echo "exit $?: $(cat "$dest/$name.err")" > "$dest/$name.fail"
  rm -f "$dest/$name.err"
}

# run BIN DEST MODEL ARGS...: the model's frames under DEST.
run() {
  local bin=$1 dest=$2 model=$3
  shift 3
  mkdir -p "$dest"
  local n
  for f in "$SW"/light-*.json; do
    n=$(basename "$f" .json)
    glview "$bin" "$dest" "$n" "$model" --lights "$f" --screenshot "$dest/$n.exr" "$@"
  done
  glview "$bin" "$dest" sum "$model" --lights "$SW/lights.json" --sum --screenshot \
    "$dest/sum.exr" "$@"
  # The held-out frames' errors against pano-relight's images (exit 4, a frame over its
  # tolerance, still prints every line).
  [[ -d "$OUTD/relight" ]] &&
    glview "$bin" "$dest" verify "$model" --lights "$SW/heldout.json" --verify "$OUTD/relight" "$@"
  # --screenshot writes the first frame, so the environment is seen in a sum.
  if [[ "$*" != *"--path seed"* ]]; then
    glview "$bin" "$dest" env "$model" --lights "$(ls "$SW"/light-*.json | head -1)" --sum \
      --env "$WORK/env.exr" --screenshot "$dest/env.exr" "$@"
  fi
}

# A small equirectangular environment (W = 2H), the same for both builds.
[[ -f "$WORK/env.exr" ]] ||
  oiiotool --pattern fill:top=2,1.5,1:bottom=0.05,0.1,0.3 64x32 3 -d float -o "$WORK/env.exr"

for OUTD in "$@"; do
  scene=$(basename "$OUTD")
  SW="$WORK/lights/$scene"
  mkdir -p "$SW"
  lights_for "$OUTD" "$SW" "${LIGHTS:-all}"
  configs=()
  for m in pack fit; do
    [[ -f "$OUTD/$m/$m.json" ]] || continue
    configs+=("$m-modern|$OUTD/$m|" "$m-seedpoint|$OUTD/$m|--point-model seed")
    [[ -f "$OUTD/ycube/ycube.json" ]] && configs+=("$m-seed|$OUTD/$m|--path seed --ycube $OUTD/ycube")
  done
  for d in "$OUTD"/sweep/pack-*-cpca-* ; do
    [[ -f "$d/pack.json" ]] || continue
    configs+=("$(basename "$d")-buffer|$d|" "$(basename "$d")-lookup|$d|--cpca-directional lookup")
  done
  for d in "$OUTD"/sweep/fit-vis-* "$OUTD"/sweep/pack-*-vis-*; do
    [[ -f "$d/fit.json" || -f "$d/pack.json" ]] && configs+=("$(basename "$d")|$d|")
  done
  for c in "${configs[@]}"; do
    IFS='|' read -r name model args <<< "$c"
    [[ -n "${SKIP:-}" && "$name" =~ $SKIP ]] && continue
    echo "== $scene $name ($model $args)" >&2
    # shellcheck disable=SC2086
    [[ -n "${REUSE_OLD:-}" && -d "$WORK/old/$scene/$name" ]] ||
      run "$OLD" "$WORK/old/$scene/$name" "$model" $args
    # shellcheck disable=SC2086
    run "$NEW" "$WORK/new/$scene/$name" "$model" $args
  done
done

status=0 count=0
while IFS= read -r f; do
  rel=${f#"$WORK/old/"}
  count=$((count + 1))
  if ! cmp -s "$f" "$WORK/new/$rel"; then
    echo "DIFFERS: $rel"
    status=1
  fi
done < <(find "$WORK/old" -type f | sort)
echo "compared $count files: $([[ $status -eq 0 ]] && echo all byte-identical || echo some differ)"
exit $status
