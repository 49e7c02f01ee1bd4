#!/usr/bin/env bash
# Cost of `toponav run`'s recorders (issue 21): wall time of the same
# episodes plain, with --mcap and with --rerun, alternating within each
# repetition so machine load hits all three alike, on one core. Also
# checks that every episode.json is byte-identical across the three and
# with a binary built without the `rerun` feature.
#   bench/record_overhead.sh            -> results/record_overhead.json
# Env: REPS (3), SEEDS ("1000000 1000001 1000002 1000003 1000004"),
# METHOD (toponav), SCENARIO (features), CORE (0).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
reps=${REPS:-3}
seeds=${SEEDS:-"1000000 1000001 1000002 1000003 1000004"}
method=${METHOD:-toponav}
scenario=${SCENARIO:-features}
core=${CORE:-0}
cargo build --release -q -p toponav-cli
cp target/release/toponav "$root/target/toponav-plain"
cargo build --release -q -p toponav-cli --features rerun
bin=target/release/toponav
tmp=$(mktemp -d)
declare -A total=([plain]=0 [mcap]=0 [rerun]=0)
for r in $(seq "$reps"); do
  for mode in plain mcap rerun; do
    t0=$(date +%s.%N)
    for s in $seeds; do
      extra=()
      [[ $mode == mcap ]] && extra=(--mcap "$tmp/$s.mcap")
      [[ $mode == rerun ]] && extra=(--rerun "$tmp/$s.rrd")
      taskset -c "$core" "$bin" run --scenario "$scenario" --method "$method" --seed "$s" \
        --out "$tmp/$mode-$s" "${extra[@]}" > /dev/null
    done
    t1=$(date +%s.%N)
    total[$mode]=$(python3 -c "print(${total[$mode]} + $t1 - $t0)")
  done
done
for s in $seeds; do
  taskset -c "$core" target/toponav-plain run --scenario "$scenario" --method "$method" --seed "$s" --out "$tmp/nofeature-$s" > /dev/null
  for mode in mcap rerun nofeature; do
    cmp -s "$tmp/plain-$s/episode.json" "$tmp/$mode-$s/episode.json" \
      || { echo "episode.json differs: $mode seed $s"; exit 1; }
  done
done
mkdir -p results
python3 - "$reps" "$seeds" "${total[plain]}" "${total[mcap]}" "${total[rerun]}" "$tmp" <<'PY'
import json, os, sys
reps, seeds, plain, mcap, rerun, tmp = sys.argv[1:]
n = int(reps) * len(seeds.split())
size = lambda ext: sum(os.path.getsize(os.path.join(tmp, f)) for f in os.listdir(tmp) if f.endswith(ext)) / len(seeds.split())
out = {
    "episodes": n,
    "plain_s_per_episode": float(plain) / n,
    "mcap_s_per_episode": float(mcap) / n,
    "rerun_s_per_episode": float(rerun) / n,
    "mcap_ratio": float(mcap) / float(plain),
    "rerun_ratio": float(rerun) / float(plain),
    "mcap_mb_per_episode": size(".mcap") / 1e6,
    "rerun_mb_per_episode": size(".rrd") / 1e6,
    "episode_json_identical": True,
}
json.dump(out, open("results/record_overhead.json", "w"), indent=1)
print(json.dumps(out, indent=1))
PY
rm -rf "$tmp"
