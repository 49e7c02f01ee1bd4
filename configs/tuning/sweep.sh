#!/usr/bin/env bash
# Tunes one configuration key of the given methods on validation seeds
# (issue 17, part 4) and prints one line per value with the objective:
# the mean over methods and scenarios of (success + SPL) / 2.
#
#   configs/tuning/sweep.sh KEY "V1 V2 ..." METHODS [EPISODES] [SEED]
#
# KEY is a dotted config key (`experience.edge_candidate_m`), METHODS is
# comma-separated (`ltvn,ving`). Runs `toponav eval` once per value on
# validation seeds (default 1000000, 30 episodes per scenario: 3 worlds x
# 10 pairs) into ${OUT:-runs/tuning}/KEY/VALUE. Evaluation seeds
# (2000000 and up) are refused: tuning on them would leak into the report.
# The records of the sweeps we ran are the *.toml files beside this script.
set -euo pipefail
key=${1:?usage: sweep.sh KEY "VALUES" METHODS [EPISODES] [SEED]}
values=${2:?values}
methods=${3:?methods}
episodes=${4:-30}
seed=${5:-1000000}
bin=${TOPONAV:-target/release/toponav}
out=${OUT:-runs/tuning}/$key
if (( seed >= 2000000 )); then
    echo "sweep.sh: seed $seed is an evaluation seed; tune on validation seeds (1000000-1999999)" >&2
    exit 2
fi
section=${key%.*}
field=${key##*.}
mkdir -p "$out"
for v in $values; do
    printf '[%s]\n%s = %s\n' "$section" "$field" "$v" > "$out/$v.toml"
    "$bin" eval --methods "$methods" --episodes "$episodes" --seed "$seed" \
        --jobs "${JOBS:-1}" --config "$out/$v.toml" --out "$out/$v" > "$out/$v.log" 2>&1
    python3 - "$out/$v/results.json" "$v" <<'PY'
import json, sys
rows = json.load(open(sys.argv[1]))["rows"]
obj = sum((r["success_rate"] + r["spl"]) / 2 for r in rows) / len(rows)
cells = " ".join(f'{r["method"]}/{r["scenario"]}={r["success_rate"]*100:.0f}%/{r["spl"]:.2f}' for r in rows)
print(f"value {sys.argv[2]}: objective {obj:.4f}  {cells}")
PY
done
