#!/usr/bin/env bash
# Writes the fuzz seeds that pshield itself produces (certificates, traces,
# policies) into tests/fuzz/corpus/, for the scenarios the fuzz targets read
# them against. Run again when the canonical scenario text or a format
# changes (a seed of another scenario digest only exercises the digest check).
# Usage: tests/fuzz/make_seeds.sh PSHIELD_BINARY
set -euo pipefail
bin=$1
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
out=$src/tests/fuzz/corpus
good=$src/tests/data/good/two_agents_see_each_other.json
blind=$src/tests/data/good/blind_agents_two_apart_collide.json
mkdir -p "$out"/{certificate,policy,trace}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$bin" certify "$good" -q -o "$tmp/certified.cert"
"$bin" certify "$good" -q --method exhaustive --performance-episodes 1 -o "$tmp/certified_exhaustive.cert" || true
"$bin" certify "$blind" -q -o "$tmp/violated.cert" || [ $? -eq 1 ]
cp "$tmp"/*.cert "$out/certificate/"

"$bin" run "$good" -q --episodes 1 --trace "$out/trace/ours.trace.json"
"$bin" run "$good" -q --method iql --episodes 1 --trace "$out/trace/iql.trace.json"

"$bin" train "$good" -q -o "$out/policy/ours_q_learning.json" --episodes 50
"$bin" train "$good" -q -o "$out/policy/ours_exact.json" --pretrain exact
"$bin" train "$good" -q -o "$out/policy/iql.json" --method iql --episodes 50
du -sh "$out"/*
