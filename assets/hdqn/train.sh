#!/usr/bin/env bash
# The runs that make the shipped h-DQN weights (issue 16's protocol).
#
#   assets/hdqn/train.sh METHOD SEED [STEPS]
#
# trains METHOD with training seed SEED into runs/train/METHOD-sSEED
# (resuming from its checkpoint when one is there), with validation rounds
# of 150 episodes (50 per scenario: 25 validation worlds x 2 pairs, seeds
# 1000000-1499999) every 100 000 steps, checkpoints every 100 000 steps,
# 2 start/goal pairs per training world, and the checkpoint rule fixed
# before the runs: the weights of the last round of the best 3-round moving
# average of the validation score ((success + SPL) / 2). The shipped
# folder is then <out>/weights/ (see assets/hdqn/README.md). The default
# budget is the paper's 1 000 000 environment steps.
set -euo pipefail
method=${1:?usage: train.sh METHOD SEED [STEPS]}
seed=${2:?usage: train.sh METHOD SEED [STEPS]}
steps=${3:-1000000}
bin=${TOPONAV:-target/release/toponav}
out=${OUT_ROOT:-runs/train}/$method-s$seed
args=(train --method "$method" --seed "$seed" --steps "$steps" --out "$out"
      --validate-every 100000 --checkpoint-every 100000
      --validation-episodes 50 --train-pairs 2)
if [[ -f $out/checkpoint/train_state.json || -f $out/checkpoint.old/train_state.json ]]; then
    args+=(--resume)
fi
exec "$bin" "${args[@]}"
