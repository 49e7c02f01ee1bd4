#!/usr/bin/env bash
# Copies a finished `toponav train` run into the shipped weights folder:
#
#   assets/hdqn/install.sh RUN_DIR METHOD
#
# takes RUN_DIR/weights/{meta,sub}.safetensors + state.json (the weights the
# checkpoint rule picked), weights.json, train_log.csv, validation.csv,
# curve.png and (runs since the probes) probes.csv into assets/hdqn/METHOD/.
set -euo pipefail
run=${1:?usage: install.sh RUN_DIR METHOD}
method=${2:?usage: install.sh RUN_DIR METHOD}
dest=$(dirname "$0")/$method
test -f "$run/weights.json" || { echo "install.sh: $run/weights.json missing (run not finished)" >&2; exit 2; }
mkdir -p "$dest"
cp "$run"/weights/meta.safetensors "$run"/weights/sub.safetensors "$run"/weights/state.json "$dest"/
cp "$run"/weights.json "$run"/train_log.csv "$run"/validation.csv "$run"/curve.png "$dest"/
if [[ -f $run/probes.csv ]]; then cp "$run"/probes.csv "$dest"/; fi
echo "installed $run -> $dest"
