#!/usr/bin/env bash
# Runs the benchmarks that `make bench` built (nothing is built here) and writes Google Benchmark JSON into
# BUILD/bench/: bench_solver.json (solver phases on a grid Laplacian), bench_module.json (whole
# `conformod module` processes on subdivided scans), plus RESULTS.md, a markdown summary of both.
# Usage: scripts/run-bench.sh BUILD_DIR [--quick]   (--quick: meshes below 200K vertices, fewer solver variants)
set -euo pipefail
build=${1:?usage: scripts/run-bench.sh BUILD_DIR [--quick]}
quick=${2:-}
out="$build/bench"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
for b in bench_solver bench_module; do
  if [ ! -x "$out/$b" ]; then
    echo "run-bench: $out/$b not built (configure with -DCONFORMOD_BUILD_BENCH=ON and run 'make bench')" >&2
    exit 1
  fi
done
read -r load _ < /proc/loadavg
if awk -v l="$load" -v n="$(nproc)" 'BEGIN { exit !(l > n / 2) }'; then
  echo "run-bench: load average $load on $(nproc) cores; timings will be noisy" >&2
fi

solver_filter='.*'
module_quick=''
if [ "$quick" = "--quick" ]; then
  solver_filter='grid/(library|stock_openmp|eigen_ldlt)/.*/365'
  module_quick='--quick'
fi
"$out/bench_solver" --benchmark_filter="$solver_filter" \
  --benchmark_out="$out/bench_solver.json" --benchmark_out_format=json
# Random interleaving: the baseline (small pages) and this build's runs alternate, so drifting load hits both.
"$out/bench_module" --work-dir="$out/meshes" $module_quick --benchmark_enable_random_interleaving=true \
  --benchmark_out="$out/bench_module.json" --benchmark_out_format=json
python3 "$here/../bench/summarize.py" "$out/bench_solver.json" "$out/bench_module.json" > "$out/RESULTS.md"
echo "run-bench: wrote $out/bench_solver.json $out/bench_module.json $out/RESULTS.md" >&2
# The shape layer (Python package; python3-distributed): retrieval figures, and indexing throughput of
# `index add --jobs 2` against `--scheduler` with 2 local Dask workers on the same 200 20K-vertex meshes.
PYTHONPATH="$build/python" /usr/bin/python3 "$here/../bench/retrieval_benchmark.py" --json "$out/retrieval.json" \
  > "$out/retrieval.md"
PYTHONPATH="$build/python" /usr/bin/python3 "$here/../bench/dask_throughput.py" "$build/conformod" \
  $([ "$quick" = "--quick" ] && echo "--files 40") --json "$out/dask_throughput.json" > "$out/dask_throughput.md"
echo "run-bench: wrote $out/retrieval.{json,md} $out/dask_throughput.{json,md}" >&2
