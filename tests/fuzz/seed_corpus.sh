#!/bin/sh
# Seed corpora for the libFuzzer targets, from the bad-input corpus and good
# files: tests/fuzz/seed_corpus.sh OUT (default corpus/) makes OUT/obj,
# OUT/toml, OUT/options, OUT/csv and OUT/pfm. libFuzzer adds what it finds to
# the first folder it is given, so the seeds are copies, never tests/data.
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-corpus}
mkdir -p "$out/obj" "$out/toml" "$out/options" "$out/csv" "$out/pfm"
cp "$root"/tests/data/bad/*.obj "$root"/tests/data/bad/*.mtl "$root"/experiments/scenes/*.obj "$out/obj/"
cp "$root"/tests/data/bad/*.toml "$root"/experiments/scenes/*.toml "$out/toml/"
# [options] tables: the bad-options corpus without its [[mesh]] part, and good ones.
for f in "$root"/tests/data/bad_options/*.toml; do
    sed -n '/^\[options\]/,$p' "$f" | sed '1d' >"$out/options/$(basename "$f")"
done
printf 'method = "uniform"\nmax-edge = 0.1\nthreads = 2\n' >"$out/options/uniform"
printf 'method = "hierarchical"\nbounds-epsilon = 1e-3\nrender = "none"\n' >"$out/options/hierarchical"
cp "$root"/tests/data/*.csv "$out/csv/"
head -3 "$root/tests/data/cornell_reference.csv" >"$out/csv/three_rows.csv"
head -1 "$root/tests/data/cornell_reference.csv" >"$out/csv/header_only.csv"
printf 'x,y,z,B_r,B_r\n1,0,1,0.5,0.6\n' >"$out/csv/duplicate_column.csv"
# PFM: colour and grey, both byte orders, a header larger than its data, truncated data.
python3 - "$out/pfm" <<'PY'
import struct, sys
d = sys.argv[1]
def pfm(name, magic, w, h, scale, vals, order="<"):
    head = f"{magic}\n{w} {h}\n{scale}\n".encode()
    open(f"{d}/{name}", "wb").write(head + struct.pack(order + "f" * len(vals), *vals))
pfm("rgb_le.pfm", "PF", 2, 2, -1.0, [0.1 * i for i in range(12)])
pfm("rgb_be.pfm", "PF", 3, 1, 1.0, [0.5] * 9, ">")
pfm("grey.pfm", "Pf", 2, 3, -1.0, [1, 2, 3, 4, 5, 6])
pfm("huge_header.pfm", "PF", 100000, 100000, -1.0, [0] * 3)
pfm("truncated.pfm", "PF", 4, 4, -1.0, [0] * 10)
PY
