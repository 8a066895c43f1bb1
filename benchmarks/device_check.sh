#!/usr/bin/env bash
# One prepared device check (issue 13), for a machine with an NVIDIA GPU, from a clean checkout:
#   bash benchmarks/device_check.sh [OUTDIR]
# Installs ibfsi with its torch extra in a fresh venv, runs the GPU-marked tests (the CPU-vs-device
# agreement tests on the device, under Taichi and then Quadrants) and the device benchmark
# (benchmarks/device.py), and writes
# OUTDIR/device_check.json + OUTDIR/device_check.md. It FAILS (exit 2), never skips, without a GPU.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:-${OUT:-device_check_out}}"
mkdir -p "$OUT"
if ! command -v nvidia-smi >/dev/null 2>&1 || ! nvidia-smi -L >/dev/null 2>&1; then
    echo "device_check: no NVIDIA GPU found (nvidia-smi missing or failing): nothing was checked" >&2
    exit 2
fi
nvidia-smi -L | tee "$OUT/gpu.txt"
python3 -m venv .venv-device
. .venv-device/bin/activate
pip install -q -e ".[test,torch]"
python -c "import torch, sys; sys.exit(0 if torch.cuda.is_available() else 3)" \
    || { echo "device_check: torch sees no CUDA device" >&2; exit 2; }
python -m pytest -q -m gpu tests/validation 2>&1 | tee "$OUT/gpu_tests.txt"
python benchmarks/device.py --arch cuda --json "$OUT/device_check.json" | tee "$OUT/device_check.md"
# the same GPU tests with Quadrants as kernel library (installed by the test extra); last, so
# that a failure here leaves the Taichi results above in place
IBFSI_KERNELS=quadrants python -m pytest -q -m gpu tests/validation 2>&1 | tee "$OUT/gpu_tests_quadrants.txt"
echo "device_check: done; results in $OUT"
