#!/usr/bin/env bash
# Load, convert and solve the classic MGF radiosity scenes (the offices, the
# hospital floor, the classroom, Soda Hall, ... that RenderPark ships), and
# print one Markdown table row per scene and method: patches, warnings, wall
# time, peak memory, and whether the solve finished, refused or timed out.
# See classic_mgf.md for where to get the scenes; they are not in this
# repository (their licence is not established).
#
# Usage: experiments/scenes/classic_mgf.sh SCENE_DIR [HRAD] [TIMEOUT_S]
#   SCENE_DIR  folder holding the .mgf files (searched recursively for the
#              top-level scenes named below; missing ones are skipped)
#   HRAD       the hrad binary (default build/bin/hrad)
#   TIMEOUT_S  time limit per solve (default 600): the solve may use
#              TIMEOUT_S x THREADS CPU seconds (what it would use in that wall
#              time on idle cores; a shared machine's wall time says little),
#              and 4 x TIMEOUT_S of wall time
# Environment: THREADS (default 2), METHODS (default "hierarchical-dm
# hierarchical"), OUT (default /tmp/hrad-classic-mgf), SCENES (default the
# list below).
set -u
dir=${1:?usage: classic_mgf.sh SCENE_DIR [HRAD] [TIMEOUT_S]}
hrad=${2:-build/bin/hrad}
limit=${3:-600}
threads=${THREADS:-2}
methods=${METHODS:-"hierarchical-dm hierarchical"}
out=${OUT:-/tmp/hrad-classic-mgf}
scenes=${SCENES:-"cube.mgf corridor.mgf office3/office.mgf office2/office2.mgf hospital/hosp.mgf
  soda.mgf salon/classroom.mgf oficina001/graz.mgf"}
mkdir -p "$out"

# Runs "$@"; sets $rc (its exit code) and $tm ("wall s | CPU s | peak MB"
# table cells; CPU is user + system, the steadier figure on a loaded machine).
timed() {
    /usr/bin/time -f "%e %U %S %M" -o "$out/time.txt" "$@"
    rc=$?
    read -r wall user sys kb < <(tail -1 "$out/time.txt") || true
    tm="${wall:-?} | $(awk "BEGIN {print ${user:-0} + ${sys:-0}}") | $(( ${kb:-0} / 1024 ))"
}

echo "| scene | step | patches | warnings | wall s | CPU s | peak MB | result |"
echo "|---|---|---|---|---|---|---|---|"
for s in $scenes; do
    f="$dir/$s"
    [ -f "$f" ] || { echo "| $s | - | | | | | | not found in $dir |"; continue; }
    name=$(echo "$s" | tr '/.' '__')
    timed "$hrad" info --json "$f" > "$out/$name.info.json" 2> "$out/$name.info.err"
    if [ $rc -ne 0 ]; then
        echo "| $s | info | | | $tm | error: $(tail -1 "$out/$name.info.err") |"
        continue
    fi
    read -r patches nwarn < <(/usr/bin/python3 -c '
import json,sys; d=json.load(open(sys.argv[1]))
print(d.get("patches", "?"), len(d.get("warnings", [])))' "$out/$name.info.json")
    echo "| $s | info | $patches | $nwarn | $tm | loads |"
    timed "$hrad" convert "$f" "$out/$name.converted.obj" > /dev/null 2> "$out/$name.convert.err"
    echo "| $s | convert to OBJ | | | $tm | $([ $rc -eq 0 ] && echo ok || echo "error: $(tail -1 "$out/$name.convert.err")") |"
    for m in $methods; do
        timed bash -c 'ulimit -t "$1"; shift; exec "$@"' limit $((limit * threads)) \
            timeout $((limit * 4)) "$hrad" solve "$f" --method "$m" --threads "$threads" -q \
            --render none -o "$out/$name-$m" > /dev/null 2> "$out/$name-$m.err"
        case $rc in
            0) r="solved" ;;
            124) r="wall time above $((limit * 4)) s" ;;
            137 | 152) r="CPU time above $((limit * threads)) s" ;;
            *) r="refused: $(tail -1 "$out/$name-$m.err" | cut -c1-160)" ;;
        esac
        echo "| $s | solve $m | | | $tm | $r |"
    done
done
