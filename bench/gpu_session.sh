#!/usr/bin/env bash
# One GPU session: tests on CUDA, CPU/GPU agreement data, benchmarks. Results under $OUT.
# Run from the repository root after installing Warp and the project (see bench/NOTES.md).
set -u
export PYTHONUNBUFFERED=1
py="python3 -P"
$py -m pytest -q -p no:cacheprovider tests -k cuda 2>&1 | tail -3 | tee $OUT/pytest_cuda.txt
$py bench/gpu_check.py $OUT 2>&1 | grep -v "^Module" | tail -3
$py -m warpsph.cli bench --device cuda --dim 3 --sizes ${SIZES3:-1e5,1e6} --steps 50 \
   --variants ${VARIANTS:-plain,reorder,reorder+graph,noise+graph} 2>&1 | grep -v "^Module" | tee $OUT/bench3d.txt
$py -m warpsph.cli bench --device cuda --dim 2 --sizes 1e5,1e6 --steps 50 --variants plain,reorder+graph \
   2>&1 | grep -v "^Module" | tee $OUT/bench2d.txt
