#!/usr/bin/env bash
# The tuning budget of issue 17, part 4, the same for every method: one key
# per method, 4 values on validation set A (seed 1000000, 30 episodes per
# scenario: 3 worlds x 10 pairs), then the best two again on set B (seed
# 1000100, 50 episodes per scenario, no world shared with A): 6
# evaluations. The objective is the mean over scenarios of (success rate +
# SPL) / 2, validation seeds only (sweep.sh refuses evaluation seeds).
# `ving` and `ltvn` spent the same budget on experience.edge_candidate_m
# (its record is beside this script).
#
#   configs/tuning/all.sh [METHOD...]      # default: all five below
#
# Writes runs/tuning/<key>/... and prints the objective lines; the records
# (*.toml beside this script) were written from that output.
set -euo pipefail
cd "$(dirname "$0")/../.."
declare -A key=(
  [dwa]="dwa.weights.obstacle"
  [frontier]="frontier.w_goal"
  [topomap]="topomap.inflation_margin_m"
  [placenav]="experience.motion_sigma_m"
  [toponav-heuristic]="hdqn.rule_selection.w_goal_directedness"
)
declare -A values=(
  [dwa]="0.2 0.4 0.6 0.8"
  [frontier]="0.5 1.0 2.0 4.0"
  [topomap]="0.0 0.05 0.1 0.2"
  [placenav]="0.1 0.25 0.5 1.0"
  [toponav-heuristic]="0.5 1.0 2.0 4.0"
)
methods=("$@")
(( ${#methods[@]} )) || methods=(dwa frontier topomap placenav toponav-heuristic)
for m in "${methods[@]}"; do
  k=${key[$m]:?unknown method $m}
  echo "== $m: $k, set A"
  a=$(OUT=runs/tuning/A configs/tuning/sweep.sh "$k" "${values[$m]}" "$m" 30 1000000)
  echo "$a"
  best2=$(echo "$a" | sort -t' ' -k4 -gr | head -2 | awk '{print $2}' | tr -d ':' | tr '\n' ' ')
  echo "== $m: $k, set B: $best2"
  OUT=runs/tuning/B configs/tuning/sweep.sh "$k" "$best2" "$m" 50 1000100
done
