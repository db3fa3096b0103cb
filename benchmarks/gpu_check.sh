#!/usr/bin/env bash
# On a machine with an NVIDIA GPU: check that gloam renders on it (not on llvmpipe:
# GLOAM_REQUIRE_GPU=1 fails loudly otherwise), run the test suite there, then every
# benchmark at 1080p and 4K, and print one table of the headline figures.
#
#   benchmarks/gpu_check.sh            (from the repository root; ./dev sets up .venv)
#
# Target on a GPU: 4K with every technique on (the demo scene) at 200 fps or more.
set -euo pipefail
cd "$(dirname "$0")/.."
export GLOAM_REQUIRE_GPU=1
PY=.venv/bin/python
[ -x "$PY" ] || ./dev test >/dev/null 2>&1 || true  # creates .venv
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

echo "== devices"
GLOAM_REQUIRE_GPU= $PY -m gloam info --devices
$PY -m gloam info --json > "$out/info.json" || {
    echo "gpu_check: FAILED: no GPU device (GLOAM_REQUIRE_GPU=1 refused the default device)" >&2
    exit 1
}
renderer=$($PY -c "import json,sys; print(json.load(open('$out/info.json'))['renderer'])")
case "$renderer" in
    *llvmpipe*|*softpipe*|*swrast*) echo "gpu_check: FAILED: rendering on $renderer" >&2; exit 1 ;;
esac
echo "renderer: $renderer"

echo "== test suite on the GPU"
GLOAM_DEBUG=1 $PY -m pytest -q -p no:cacheprovider 2>&1 | tail -3

echo "== benchmarks"
$PY benchmarks/bench_pipeline.py --size 1920x1080 | tee "$out/pipeline_1080.txt"
$PY benchmarks/bench_pipeline.py --size 3840x2160 | tee "$out/pipeline_4k.txt"
$PY benchmarks/bench_peers.py --sizes 1920x1080,3840x2160 | tee "$out/peers.txt"
$PY benchmarks/bench_aa.py | tee "$out/aa.txt"
(cd benchmarks && ../$PY bench_fog.py) | tee "$out/fog.txt"
$PY benchmarks/bench_shadows.py | tee "$out/shadows.txt" || true
$PY benchmarks/bench_batch.py --size 1920x1080 --no-ray | tee "$out/batch.txt"

echo "== the demo (every technique) at 1080p and 4K, samples 1 and 4"
$PY - <<'PY' | tee "$out/demo.txt"
import statistics, time
import gloam
from gloam.cli import demo_scene
s = demo_scene()
print("| demo | samples | ms/frame | fps |\n|---|---|---|---|")
with gloam.Renderer() as r:
    for w, h in ((1920, 1080), (3840, 2160)):
        for n in (1, 4):
            for _ in range(3):
                r.render(s, width=w, height=h, samples=n)
            t = []
            for _ in range(20):
                t0 = time.perf_counter()
                r.render(s, width=w, height=h, samples=n)
                t.append(time.perf_counter() - t0)
            ms = statistics.median(t) * 1000
            print(f"| {w}x{h} | {n} | {ms:.2f} | {1000 / ms:.0f} |")
PY
echo "== summary (renderer: $renderer)"
cat "$out/demo.txt"
grep -h "gloam bare\|gloam lit" "$out"/pipeline_*.txt
