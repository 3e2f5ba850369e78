#!/bin/sh
# relight-cmp.sh — runs two builds' pano-relight on the same models and lights and cmps what they
# write: a refactor of the CPU relighters must leave every relit image byte-identical.
#
#   scripts/relight-cmp.sh OLD_BIN NEW_BIN WORK OUT...
#
# OUT: a scene's Makefile.assets output (out/attic). Models, where OUT has them: pack/, and the
# sweep's u8 SH k9, u8 cpca and every vis fit and u8 pack. Lights: the held-out lights
# (OUT/bake/heldout/heldout.json) and a list of a spot, a ranged, an inverse-falloff, a
# no-falloff point light (at the held-out point lights' first position) and a directional light;
# that list again with --threads 1; with pointlight.bin, the held-out lights with
# --directional-model nearfield and the list with --point-model seed. Each build writes
# WORK/run (so both stamp the same paths), moved to WORK/{old,new}/<scene>-<model>/. Exits 1 when
# any pair differs (listed on stdout).
set -eu
[ $# -ge 4 ] || { echo "usage: $0 OLD_BIN NEW_BIN WORK OUT..." >&2; exit 1; }
OLD=$1 NEW=$2 WORK=$3
shift 3
mkdir -p "$WORK"
run() {  # run BIN TAG OUT MODEL
  bin=$1 tag=$2 out=$3 model=$4
  held="$out/bake/heldout/heldout.json"
  name="$(basename "$out")-$(echo "$model" | tr / _)"
  rm -rf "$WORK/run"
  "$bin/pano-relight" "$out/$model" -o "$WORK/run/held" --lights "$held" -q
  "$bin/pano-relight" "$out/$model" -o "$WORK/run/extra" --lights "$WORK/extra.json" -q
  "$bin/pano-relight" "$out/$model" -o "$WORK/run/extra1" --lights "$WORK/extra.json" \
    --threads 1 -q
  if [ -f "$out/$model/pointlight.bin" ]; then
    "$bin/pano-relight" "$out/$model" -o "$WORK/run/nfdir" --lights "$held" \
      --directional-model nearfield -q
    "$bin/pano-relight" "$out/$model" -o "$WORK/run/seed" --lights "$WORK/extra.json" \
      --point-model seed -q
  fi
  mkdir -p "$WORK/$tag"
  rm -rf "${WORK:?}/$tag/$name"
  mv "$WORK/run" "$WORK/$tag/$name"
}
for out in "$@"; do
  held="$out/bake/heldout/heldout.json"
  # The point lights' first position (the origin where the scene has none).
  pos=$(python3 -c "import json,sys; l=[x for x in json.load(open(sys.argv[1]))['lights'] if x['type']=='point']; print(json.dumps(l[0]['position'] if l else [0,1,0]))" "$held")
  cat > "$WORK/extra.json" <<EOF
{"lights": [
 {"type": "spot", "position": $pos, "spot_direction": [0.2, -1.0, 0.1], "inner_cone_angle": 0.3,
  "outer_cone_angle": 0.7, "color": [1.0, 0.9, 0.8], "intensity": 6.0},
 {"type": "point", "position": $pos, "range": 4.0, "color": [1, 1, 1], "intensity": 3.0},
 {"type": "point", "position": $pos, "falloff": "inverse", "color": [0.9, 1, 1], "intensity": 2.0},
 {"type": "point", "position": $pos, "falloff": "none", "color": [1, 1, 1], "intensity": 0.5},
 {"type": "directional", "direction": [0.3, 0.8, -0.2], "color": [1, 1, 1], "intensity": 2.0}]}
EOF
  for model in pack sweep/pack-u8-k9 $(cd "$out" && ls -d sweep/pack-u8-cpca-* sweep/fit-vis-* \
      sweep/pack-u8-vis-* 2>/dev/null); do
    [ -d "$out/$model" ] || continue
    echo "== $(basename "$out") $model"
    run "$OLD" old "$out" "$model"
    run "$NEW" new "$out" "$model"
  done
done
n=0 bad=0
for f in $(cd "$WORK/old" && find . -type f | sort); do
  n=$((n + 1))
  if ! cmp -s "$WORK/old/$f" "$WORK/new/$f"; then
    echo "differs: $f"
    bad=$((bad + 1))
  fi
done
echo "compared $n files: $bad differ"
[ "$bad" -eq 0 ]
