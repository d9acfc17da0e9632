#!/usr/bin/env bash
# The CPU line every comparison script prints first: the model name, the instruction-set flags
# the per-CPU choices depend on, and the cap when ONEDNN_MAX_CPU_ISA (or DNNL_MAX_CPU_ISA) makes
# oneDNN and lcpr run as another CPU (docs/PLATFORM.md "Running as another CPU").
set -euo pipefail
model=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')
flags=$(grep -m1 '^flags' /proc/cpuinfo | tr ' ' '\n' |
  grep -E '^(avx2|fma|avx512f|avx512_bf16|avx512_vnni|avx_vnni)$' | paste -sd' ')
cap=""
if [[ -n "${ONEDNN_MAX_CPU_ISA:-}" ]]; then
  cap="; capped by ONEDNN_MAX_CPU_ISA=$ONEDNN_MAX_CPU_ISA"
elif [[ -n "${DNNL_MAX_CPU_ISA:-}" ]]; then
  cap="; capped by DNNL_MAX_CPU_ISA=$DNNL_MAX_CPU_ISA"
fi
echo "CPU: $model, flags: $flags$cap"
