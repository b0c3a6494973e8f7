#!/usr/bin/env bash
# The golden tests (tests/diffusion.rs, tests/baselines.rs and the Python tests that regenerate
# the golden files in memory) under every kernel instruction set this CPU offers and with 1 and
# 2 OpenMP threads: another CPU's arithmetic, seen on this one (issue #28). PyTorch and tch's
# libtorch read ATEN_CPU_CAPABILITY when they load and dispatch their kernels by it.
# Run by `make test-golden` (which sets the environment up); not part of `make test`.
set -uo pipefail
cd "$(dirname "$0")/.."
python="${PYO3_PYTHON:?run through make test-golden}"

flags=$(grep -m1 '^flags' /proc/cpuinfo)
capabilities=(default)
[[ $flags == *" avx2 "* && $flags == *" fma "* ]] && capabilities+=(avx2)
if [[ $flags == *" avx512f "* && $flags == *" avx512bw "* && $flags == *" avx512vl "* &&
      $flags == *" avx512dq "* ]]; then
  capabilities+=(avx512)
fi
echo "golden matrix: capabilities ${capabilities[*]} (of default avx2 avx512), threads 1 2"

# The Rust golden tests, by name.
rust_tests=(pytorch scipy formulas millionth)
failed=()
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for capability in "${capabilities[@]}"; do
  for threads in 1 2; do
    export ATEN_CPU_CAPABILITY=$capability OMP_NUM_THREADS=$threads
    used=$("$python" -c 'import torch; print(torch.backends.cpu.get_cpu_capability())')
    echo "== ATEN_CPU_CAPABILITY=$capability (torch uses ${used}) OMP_NUM_THREADS=$threads"
    if ! cargo test --release --no-fail-fast --test diffusion --test baselines -- \
        "${rust_tests[@]}" --nocapture >"$log" 2>&1; then
      failed+=("rust $capability/$threads")
      cat "$log"
    fi
    # Each test, and the golden network's worst differences against their bounds.
    grep -E '^test |^test result|^golden network|^a millionth' "$log"
    if ! "$python" -m pytest -q -s -rA -k golden python/test_diffusion_reference.py \
        python/test_baselines_reference.py >"$log" 2>&1; then
      failed+=("python $capability/$threads")
      cat "$log"
    fi
    # Each test, and each golden file's gradients (or centres) against their bound.
    grep -E "^PASSED|^FAILED|passed|failed|'family': '(gradients|centers)'" "$log"
  done
done
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "golden matrix: failed: ${failed[*]}"
  exit 1
fi
echo "golden matrix: every golden test passed under ${capabilities[*]} × 1, 2 threads"
