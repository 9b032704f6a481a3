#!/usr/bin/env bash
# Hashes of what crowd writes, for checking that a refactoring changes no output:
#   scripts/output-hashes.sh [CROWD] > before.txt; (change, rebuild); ... > after.txt; diff
# Images and GIFs are hashed as bytes; metrics without their wall-clock field (ms_per_step).
# Each shipped scenario runs its first 20 s (disk-rvo2's 3000 s would take hours) on both
# backends, so a change anywhere in the step shows within the first steps.
# Every frame is the same bytes run to run: the cull pass lists the drawn agents in agent order,
# so where two bodies meet at one depth the same one wins.
set -euo pipefail

crowd=$(realpath "${1:-target/release/crowd}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$(dirname "$0")/.."
root=$PWD

hash() { sha256sum "$@" | sed "s|  $work/|  |"; }

render() { # name, then render's arguments
    local name=$1
    shift
    "$crowd" render --out "$work/$name" "$@" > /dev/null
    find "$work/$name" -type f | sort | while read -r file; do hash "$file"; done
}

render demo --scenario plaza --distance 40 --height 22
render wave --speeds wave --frames 10
render cesium --clip tests/data/gltf/CesiumMan.glb --humans 20 --distance 4 --height 1.5 --frames 4
render stadium --humans 100000 --inside --frames 1 --no-gif --lod-colors

"$crowd" poses walk --times 0,0.1,0.5 > "$work/poses-walk.json"
"$crowd" poses tests/data/gltf/CesiumMan.glb --times 0,0.5,1.25 > "$work/poses-cesium.json"
"$crowd" gait --json "$work/gait.json" > /dev/null
hash "$work"/poses-*.json "$work/gait.json"

for scenario in "$root"/scenarios/*.scenario.xml; do
    name=$(basename "$scenario" .scenario.xml)
    for backend in cpu gpu; do
        out="$work/$name-$backend.json"
        "$crowd" simulate "$name" --backend "$backend" --seconds 20 --metrics "$out" > /dev/null
        python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); d.pop("ms_per_step"); print(json.dumps(d, sort_keys=True))' "$out" > "$out.stable"
        hash "$out.stable"
    done
done
