#!/usr/bin/env bash
# The performance comparison of issue 8, in one command: builds the benchmarks (Release, bench on)
# and prints, side by side with their peers measured in the same run, the ratios of
#   1. the landmark fit vs eos v1.5.0's figures (bench_fit: 5 iterations, contour + expressions,
#      .pts 1-based, RMS over the mapped landmarks, median of 11, one thread);
#   2. decomposing a ~9 MP photo (whole process, models included) vs
#      `oiiotool photo.jpg -d half -o photo.exr`, with the per-stage breakdown;
#   3. relighting its 9 MP AOV EXR vs `oiiotool aov.exr --mulc 1 -d half -o copy.exr`;
#   4. the SH shading pass vs a plain copy of its buffers (bench_kernels);
#   5. the per-frame cost of a sequence with the models loaded once, by resolution.
# Whole-process timings are hyperfine runs alternating the commands (A B A B …), medians of
# wall and of CPU (user + system) time: the machines are shared, and the CPU ratio is the one
# the other users disturb least.
#
#   scripts/perf.sh [--build-dir DIR] [--rounds N] [--quick]
#
# Defaults: build folder ./build-perf (configured and built here, -j2), 5 rounds. The photo is
# the shared fr_biden_official.jpg upscaled by oiiotool --resize 250% (3000 × 3000 = 9.0 MP),
# made in a temporary folder that is removed at the end. Needs ../shared (or
# $FACERELIGHT_SHARED), hyperfine, oiiotool and python3.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
build="$here/build-perf"
rounds=5
quick=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --quick) quick=1; rounds=3; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "perf.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
shared=${FACERELIGHT_SHARED:-$here/../shared}
for tool in hyperfine oiiotool python3 cmake ninja; do
  command -v "$tool" >/dev/null || { echo "perf.sh: $tool not found" >&2; exit 1; }
done
[ -f "$shared/data/faces/fr_biden_official.jpg" ] ||
  { echo "perf.sh: $shared/data/faces not found (set FACERELIGHT_SHARED)" >&2; exit 1; }
export OPENIMAGEIO_DEBUG=0 FACERELIGHT_SHARED="$shared"

echo "== build ($build)"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFACERELIGHT_BUILD_BENCH=ON \
  >/dev/null
ninja -C "$build" -j2 facerelight bench_fit bench_kernels bench_rasterize bench_exr_write |
  grep -v '^\[' || true
bin="$build/bin"
fr="$bin/facerelight"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/facerelight-perf.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

echo
echo "== machine"
lscpu | grep -E '^(Model name|CPU\(s\)|Thread|Core|Socket|L2|L3)' | sed 's/  */ /g'
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"

# --- 1. fit ---------------------------------------------------------------------------------
echo
echo "== fit vs eos v1.5.0 (median of 11 fits, one thread: wall and thread CPU time; eos: low end of its range)"
"$bin/bench_fit" --fits=11 --benchmark_filter='^fit/' 2>/dev/null | sed -n '/^image /,$p'

# --- whole-process helpers --------------------------------------------------------------------
# alternate NAME CMD...: runs CMDs in $rounds rounds (each round: every command once, in order;
# @R@ in a command becomes the round's number) and writes the hyperfine JSON of each round to
# $tmp/NAME.N.json.
alternate() {
  local name=$1; shift
  local r c
  for ((r = 0; r < rounds; r++)); do
    local cmds=()
    for c in "$@"; do cmds+=("${c//@R@/$r}"); done
    hyperfine -N --runs 1 --style none --export-json "$tmp/$name.$r.json" "${cmds[@]}" \
      >/dev/null 2>&1
  done
}

# medians NAME: per command, median wall and CPU (user + system) seconds over the rounds.
medians() {
  python3 - "$tmp" "$1" "$rounds" <<'PY'
import json, statistics, sys
tmp, name, rounds = sys.argv[1], sys.argv[2], int(sys.argv[3])
wall, cpu = {}, {}
for r in range(rounds):
    for i, res in enumerate(json.load(open(f"{tmp}/{name}.{r}.json"))["results"]):
        wall.setdefault(i, []).extend(res["times"])
        cpu.setdefault(i, []).append(res["user"] + res["system"])
with open(f"{tmp}/{name}.medians", "w") as out:
    for i in sorted(wall):
        out.write(f"{statistics.median(wall[i]):.4f} {statistics.median(cpu[i]):.4f}\n")
PY
}

# row LABEL I J: "label  ours  peer  ratio" from the medians of commands I (ours) and J (peer).
ratio_rows() {
  python3 - "$tmp/$1.medians" "$2" <<'PY'
import sys
rows = [tuple(map(float, l.split())) for l in open(sys.argv[1])]
labels = sys.argv[2].split("|")
peer = rows[0]
print(f"  {'':34s} {'wall s':>8s} {'cpu s':>8s} {'wall ratio':>11s} {'cpu ratio':>10s}")
for label, (w, c) in zip(labels, rows):
    print(f"  {label:34s} {w:8.3f} {c:8.3f} {w / peer[0]:11.2f} {c / peer[1]:10.2f}")
PY
}

# --- 2. decompose a 9 MP photo ---------------------------------------------------------------
oiiotool "$shared/data/faces/fr_biden_official.jpg" --resize 250% -o "$tmp/photo.jpg"
# A first run outside the timing (it writes the landmark predictor's private cache file once).
"$fr" -q "$tmp/photo.jpg" --decompose -o "$tmp/aov.exr"
echo
echo "== decompose $(oiiotool --info "$tmp/photo.jpg" | sed 's/.*: *//') vs oiiotool -d half" \
  "($rounds alternating rounds, medians)"
alternate decompose \
  "oiiotool $tmp/photo.jpg -d half -o $tmp/photo.exr" \
  "$fr -q $tmp/photo.jpg --decompose -o $tmp/aov.@R@.exr" \
  "$fr -q $tmp/photo.jpg --decompose" \
  "$fr -q $tmp/photo.jpg"
medians decompose
ratio_rows decompose "oiiotool -d half (peer)|facerelight --decompose -o|  without -o (no EXR write)|  read only (no decompose)"
echo
echo
echo "  per stage (medians over the rounds of the in-process stage times, ms, wall clock):"
for ((r = 0; r < rounds; r++)); do
  oiiotool --info -v "$tmp/aov.$r.exr" | grep 'facerelight:fit:' >"$tmp/fit.$r.txt"
done
python3 - "$tmp" "$rounds" <<'PY'
import json, re, statistics, sys
tmp, rounds = sys.argv[1], int(sys.argv[2])
rows = [tuple(map(float, l.split())) for l in open(f"{tmp}/decompose.medians")]
stages = {}
for r in range(rounds):
    line = open(f"{tmp}/fit.{r}.txt").read().strip()
    j = json.loads(re.search(r'facerelight:fit: "(.*)"$', line).group(1).replace('\\"', '"'))
    for k, v in j["timings_ms"].items():
        stages.setdefault(k, []).append(v)
med = {k: statistics.median(v) for k, v in stages.items()}
named = ["srgb", "predictor_load", "detect", "landmarks", "fit", "raster", "solve"]
for k in named:
    if k in med:
        print(f"    {k:30s} {med[k]:9.1f}")
inner = med.get("total", 0.0)
print(f"    {'other (layers, metadata)':30s} {inner - sum(med.get(k, 0.0) for k in named):9.1f}")
print(f"    {'decompose() total':30s} {inner:9.1f}")
print("  per process step (differences of the medians above, ms):   wall      cpu")
full, nowrite, readonly = rows[1], rows[2], rows[3]
print(f"    {'start + read photo':30s} {readonly[0] * 1e3:9.1f} {readonly[1] * 1e3:8.1f}")
print(f"    {'models + decompose':30s} {(nowrite[0] - readonly[0]) * 1e3:9.1f} "
      f"{(nowrite[1] - readonly[1]) * 1e3:8.1f}")
print(f"    {'EXR write (19 channels)':30s} {(full[0] - nowrite[0]) * 1e3:9.1f} "
      f"{(full[1] - nowrite[1]) * 1e3:8.1f}")
PY

# --- 3. relight the 9 MP AOV EXR -------------------------------------------------------------
echo
# The peer takes ~4x longer here than the decompose peer: at most 3 rounds keep the script short.
relight_rounds=$((rounds < 3 ? rounds : 3))
echo "== relight the 9 MP AOV EXR vs oiiotool --mulc 1 -d half ($relight_rounds alternating rounds)"
saved_rounds=$rounds
rounds=$relight_rounds
alternate relight \
  "oiiotool $tmp/aov.exr --mulc 1 -d half -o $tmp/copy.exr" \
  "$fr -q $tmp/aov.exr --relight rembrandt -o $tmp/relit.exr" \
  "$fr -q $tmp/aov.exr"
medians relight
ratio_rows relight "oiiotool --mulc 1 -d half (peer)|facerelight --relight rembrandt -o|  read only (no relight, no write)"
rounds=$saved_rounds

# --- 4. kernels --------------------------------------------------------------------------------
echo
echo "== kernels (in process; ratio to the bound measured in the same iterations)"
"$bin/bench_kernels" --benchmark_filter='ShShade/size:3000|NormalEquations/size:1024/threads:1' \
  --benchmark_format=json >"$tmp/kernels.json" 2>/dev/null
python3 - "$tmp/kernels.json" <<'PY'
import json, sys
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    n = b["name"].replace("/real_time", "")
    if "shade_ms" in b:
        print(f"  {n:38s} shade {b['shade_ms']:6.1f} ms  copy {b['copy_ms']:6.1f} ms  "
              f"shade/copy: wall {b['shade_over_copy']:.2f}  cpu {b['shade_over_copy_cpu']:.2f}")
    else:
        print(f"  {n:38s} accumulate {b['accumulate_ms']:6.1f} ms  read {b['read_ms']:5.1f} ms  "
              f"{b['cpu_ns_per_px']:.1f} cpu ns/px")
PY

# --- 5. sequences ------------------------------------------------------------------------------
echo
echo "== sequence: per-frame cost with the models loaded once (frames 1-N in one process)"
frames=5
[ "$quick" = 1 ] && frames=3
printf "  %-16s %10s %12s %16s %16s\n" resolution "1 frame s" "$frames frames s" "per frame wall s" \
  "per frame cpu s"
for size in 1024 2048 3000; do
  d="$tmp/seq$size"
  mkdir -p "$d"
  oiiotool "$shared/data/faces/fr_biden_official.jpg" --resize "${size}x${size}" -o "$d/plate.0001.jpg"
  for ((f = 2; f <= frames; f++)); do ln -sf plate.0001.jpg "$d/plate.$(printf %04d $f).jpg"; done
  hyperfine -N --runs 1 --style none --export-json "$d/t.json" \
    "$fr -q --frames 1-1 $d/plate.#.jpg --decompose -o $d/aov.#.exr" \
    "$fr -q --frames 1-$frames $d/plate.#.jpg --decompose -o $d/aov.#.exr" >/dev/null 2>&1
  python3 - "$d/t.json" "$size" "$frames" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["results"]
one, many, n = r[0]["mean"], r[1]["mean"], int(sys.argv[3])
cpu = [x["user"] + x["system"] for x in r]
mp = int(sys.argv[2]) ** 2 / 1e6
label = f"{sys.argv[2]}² ({mp:.1f} MP)"
print(f"  {label:16s} {one:10.2f} {many:12.2f} {(many - one) / (n - 1):16.2f} "
      f"{(cpu[1] - cpu[0]) / (n - 1):16.2f}")
PY
  rm -rf "$d"
done
echo
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
