#!/usr/bin/env bash
# Run HERE, before a device session (pip needs the network): puts the Python
# 3.12 wheels that the device image lacks into .whl/ (git-ignored through
# .git/info/exclude) and slims taichi's, so that they travel with the tree
# (carry [".whl"]). Versions: those of the dev environment.
set -euo pipefail
cd "$(dirname "$0")/../.."
grep -qx '/.whl/' .git/info/exclude 2>/dev/null || echo '/.whl/' >> .git/info/exclude
rm -rf .whl && mkdir .whl
python3 -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 --implementation cp \
    --platform manylinux_2_28_x86_64 --platform manylinux_2_27_x86_64 --platform manylinux_2_17_x86_64 \
    --platform manylinux2014_x86_64 --platform manylinux1_x86_64 -d .whl \
    taichi==1.7.4 dill==0.4.1 colorama==0.4.6 pydantic==2.14.4 pydantic_core==2.50.5 \
    annotated-types==0.8.0 typing-inspection==0.4.5 zarr==3.1.6 numcodecs==0.16.6 \
    donfig==0.8.1.post1 google-crc32c==1.9.1
python3 benchmarks/gpu/slim_wheel.py .whl/taichi-*.whl
du -cb .whl/*.whl | tail -1
