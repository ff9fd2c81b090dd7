#!/usr/bin/env bash
# Builds the fuzzers' seed corpora into OUT_DIR/{carmen,g2o,map} (a build folder: the
# seeds are generated, never committed):
#   carmen  the first lines of each shared log ($HSLAM_DATA_DIR/radish/*.clf.bz2, default
#           ../shared/data) and of two simulated runs, plain and as small .gz/.bz2 pieces
#           (the reader picks the decoder by magic bytes), plus one line of every message;
#   map     "YAML, separator, image" inputs (fuzz/map_io_fuzzer.cpp): the simulator's world
#           map and tiny hand-written PGM (P5, P2, 16-bit) and PNG maps;
#   g2o     small hand-written graphs, plain and gzip;
#   config  YAML configuration files (fuzz/config_fuzzer.cpp): the shipped
#           data/config/default.yaml, partial files in block and flow style, anchors and
#           aliases, CRLF, and files the loader must refuse (unknown key, wrong type, bad
#           value, syntax error);
#   mcap    the MCAP fixtures of tests/fixtures/bag (written by @mcap/core: chunks none, lz4,
#           zstd; unchunked; truncated; bad messages);
#   cdr     one CDR message of each type read (tests/fixtures/bag/cdr: LaserScan, Odometry,
#           Imu, TFMessage, written by the same independent writer).
# The simulated seeds need build/bin/hslam (HSLAM_BIN); without it they are skipped.
#   fuzz/make_corpus.sh OUT_DIR
set -euo pipefail
if [[ $# -ne 1 ]]; then
  echo "usage: fuzz/make_corpus.sh OUT_DIR" >&2
  exit 2
fi
mkdir -p "$1"
out=$(cd "$1" && pwd)
cd "$(dirname "$0")/.."
data_dir=${HSLAM_DATA_DIR:-../shared/data}
hslam=${HSLAM_BIN:-build/bin/hslam}
rm -rf "$out/carmen" "$out/g2o" "$out/map" "$out/config" "$out/sim" "$out/mcap" "$out/cdr"
mkdir -p "$out/carmen" "$out/g2o" "$out/map" "$out/config" "$out/mcap" "$out/cdr"

# The first N lines of a log (read to the end would be wasted: head closes the pipe).
first_lines() { { "${@:2}" || true; } | head -n "$1"; }

# log_seeds NAME LINES COMMAND...: the first LINES and 20 lines of COMMAND's output, plain,
# and the first 40 lines as .gz and .bz2.
log_seeds() {
  local name=$1 lines=$2
  shift 2
  first_lines "$lines" "$@" >"$out/carmen/$name-$lines.clf"
  head -n 20 "$out/carmen/$name-$lines.clf" >"$out/carmen/$name-20.clf"
  head -n 40 "$out/carmen/$name-$lines.clf" | gzip -9 -n >"$out/carmen/$name-40.clf.gz"
  head -n 40 "$out/carmen/$name-$lines.clf" | bzip2 -9 >"$out/carmen/$name-40.clf.bz2"
}

shopt -s nullglob
logs=("$data_dir"/radish/*.clf.bz2)
if ((${#logs[@]} == 0)); then echo "make_corpus: no shared logs in $data_dir/radish" >&2; fi
for log in "${logs[@]}"; do
  log_seeds "$(basename "$log" .clf.bz2)" 300 bzip2 -dc "$log"
done

cat >"$out/carmen/every-message.clf" <<'LOG'
# one line of each message the reader knows
PARAM robot_frontlaser_offset 0.1 0.0 host 0.0
PARAM robot_front_laser_max 8.0
ODOM 1.0 2.0 0.5 0.1 0.01 0 1.00 host 1.00
FLASER 5 1.0 2.0 nan 0 8.0 1.0 2.0 0.5 1.0 2.0 0.5 1.05 host 1.05
RLASER 4 1.0 2.0 3.0 4.0 1.0 2.0 0.5 1.0 2.0 0.5 1.06 host 1.06
ROBOTLASER1 0 -1.5708 3.1416 1.5708 5.6 0.01 0 3 1 2 5.6 3 10 20 30 1.2 2.0 0.5 1.0 2.0 0.5 0.1 0.01 0.3 0.2 0.25 1.10 host 1.10
ROBOTLASER2 0 -1.5708 3.1416 1.5708 5.6 0.01 0 3 1 2 3 0 0.8 2.0 3.6 1.0 2.0 0.5 0 0 0 0 0 1.11 host 1.11
RAWLASER1 0 -1.5708 3.1416 1.5708 30 0.01 0 3 1 inf 3 0 1.12 host 1.12
RAWLASER4 0 -2.0 4.0 0.5 30 0.01 0 2 1 2 2 7 8 1.13 host 1.13
IMU 0.25 0.1 -0.2 1.14 host 1.14
IMU 0.1 0.2 9.8 1 0 0 0 0.3 0.2 0.1 0.01 0.02 0.5 1.15 host 1.15
SYNC tag 1.16 host 1.16
LOG
gzip -9 -n -c "$out/carmen/every-message.clf" >"$out/carmen/every-message.clf.gz"
bzip2 -9 -c "$out/carmen/every-message.clf" >"$out/carmen/every-message.clf.bz2"

# The separator of fuzz/map_io_fuzzer.cpp between the YAML and the image bytes.
separator=$'\n@@PGM@@\n'
map_seed() {  # map_seed NAME YAML_TEXT IMAGE_FILE
  { printf '%s' "$2" "$separator"; cat "$3"; } >"$out/map/$1"
}
yaml='image: map.pgm
resolution: 0.05
origin: [-1.0, 2.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
'
images="$out/map/.images"
mkdir -p "$images"
printf 'P5\n4 3\n255\n\xfe\xfe\x00\xcd\xfe\x00\x00\xcd\xcd\xcd\xfe\xfe' >"$images/p5.pgm"
printf 'P2\n# ascii\n3 2\n100\n0 50 100\n100 0 42\n' >"$images/p2.pgm"
printf 'P5 2 2 65535\n\xff\xff\x00\x00\x80\x00\x12\x34' >"$images/p5-16bit.pgm"
printf '\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x04\x00\x00\x00\x03\x08\x00\x00\x00\x00\x91\x9f\xf1\x1a\x00\x00\x00\x16\x49\x44\x41\x54\x78\xda\x63\xf8\xf7\x8f\xe1\x2c\xc3\x3f\x06\x20\x71\xf6\xec\xbf\x7f\x00\x39\xf9\x08\x2b\x13\x7f\x4d\x95\x00\x00\x00\x00\x49\x45\x4e\x44\xae\x42\x60\x82' >"$images/grey.png"
map_seed p5 "$yaml" "$images/p5.pgm"
map_seed p2-raw "${yaml}mode: raw
" "$images/p2.pgm"
map_seed p5-16bit-negate "${yaml/negate: 0/negate: true}mode: scale
" "$images/p5-16bit.pgm"
map_seed png "${yaml/origin: \[-1.0, 2.0, 0.0\]/origin: [0, 0, 1.5707963]}" "$images/grey.png"
map_seed flow-style '{image: map.pgm, resolution: 0.1, origin: [0, 0, 0], negate: false, occupied_thresh: 0.9, free_thresh: 0.1, mode: trinary}' "$images/p5.pgm"

if [[ -x "$hslam" ]]; then
  "$hslam" simulate --world office --imu --seed 1 --out "$out/sim/office" >/dev/null
  "$hslam" simulate --world corridor-loop --laser urg04lx --seed 2 --out "$out/sim/corridor" \
    >/dev/null
  log_seeds sim-office-imu 300 cat "$out/sim/office/log.clf"
  log_seeds sim-corridor-urg04lx 100 cat "$out/sim/corridor/log.clf"
  map_seed sim-office "$(sed 's/^image: .*/image: map.pgm/' "$out/sim/office/world.yaml")" \
    "$out/sim/office/world.pgm"
  rm -rf "$out/sim"
else
  echo "make_corpus: $hslam not built, skipping the simulated seeds" >&2
fi
rm -rf "$images"

cat >"$out/g2o/square.g2o" <<'G2O'
# a square loop: 4 poses, 4 odometry edges, the first pose fixed
VERTEX_SE2 0 0 0 0
VERTEX_SE2 1 1.0 0.0 1.5707963
VERTEX_SE2 2 1.0 1.0 3.1415926
VERTEX_SE2 3 0.0 1.0 -1.5707963
FIX 0
EDGE_SE2 0 1 1.0 0 1.5707963 100 0 0 100 0 1000
EDGE_SE2 1 2 1.0 0 1.5707963 100 0 0 100 0 1000
EDGE_SE2 2 3 1.0 0 1.5707963 100 0 0 100 0 1000
EDGE_SE2 3 0 1.0 0 1.5707963 50 2.5 -1 80 0.5 400
G2O
printf 'VERTEX_SE2 7 -3.5e2 1e-3 0.25\r\nVERTEX_SE2 -2 4 5 6\r\nFIX 7 -2\r\n' \
  >"$out/g2o/crlf-negative-ids.g2o"
printf 'VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 0 0 0\n' \
  >"$out/g2o/semidefinite.g2o"
printf 'VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 0 0 0 0 1 0 0 1 0 1' >"$out/g2o/self-edge-no-newline.g2o"
gzip -9 -n -c "$out/g2o/square.g2o" >"$out/g2o/square.g2o.gz"
bzip2 -9 -c "$out/g2o/square.g2o" >"$out/g2o/square.g2o.bz2"

cp data/config/default.yaml "$out/config/default.yaml"
cat >"$out/config/partial.yaml" <<'YAML'
# a few keys of each kind: the others keep their defaults
frontend:
  energy_c: 80
  particles:
    count: 7
  motion: imu-psm
  measurement: likelihood-field
  map_mode: per-particle
  fusion: {mode: scalar}
  refine: false
  seed: 18446744073709551615
psm:
  max_range_m: +8.5e0
  median_window: 1
grid:
  resolution_m: "0.1"
reader:
  strict: true
localization:
YAML
cat >"$out/config/flow-style.yaml" <<'YAML'
{psm: {max_range_m: 8.5, min_range_m: 0.05}, grid: {resolution_m: 0.025},
 reader: {max_kept_warnings: 0}, frontend: {velocity: {}}}
YAML
cat >"$out/config/anchors.yaml" <<'YAML'
---
localization:
  likelihood: &field
    sigma_hit_m: 0.3
    beam_stride: 2
  global_likelihood: *field
  motion: &noise {alpha1: 0.01, alpha2: 0.02}
frontend:
  proposal: *noise
...
YAML
printf 'laser_odometry:\r\n  gate_chi2: 9.21\r\n  max_speed_mps: 2.5\r\n' >"$out/config/crlf.yaml"
printf '# only a comment\n' >"$out/config/comment-only.yaml"
printf 'frontend:\n  particles:\n    cuont: 7\n' >"$out/config/unknown-key.yaml"
printf 'frontend:\n  energy_c: [1, 2]\n  refine: yes\n' >"$out/config/wrong-type.yaml"
printf 'psm:\n  median_window: 4\n' >"$out/config/invalid-value.yaml"
printf 'frontend: [1, 2\n' >"$out/config/syntax-error.yaml"
printf 'grid:\n  resolution_m: 0.1\n  resolution_m: 0.2\n' >"$out/config/duplicate-key.yaml"
printf -- '- psm\n- grid\n' >"$out/config/list.yaml"

cp tests/fixtures/bag/*.mcap "$out/mcap/"
cp tests/fixtures/bag/cdr/*.cdr "$out/cdr/"

for corpus in carmen g2o map config mcap cdr; do
  echo "make_corpus: $out/$corpus: $(find "$out/$corpus" -type f | wc -l) seeds," \
    "$(du -sk "$out/$corpus" | cut -f1) KiB"
done
