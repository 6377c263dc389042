#!/usr/bin/env bash
# The PPO baseline's campaign on the gridnet env (docs/gridnet.md#training-with-ppo): examples/ppo_gridnet.py, three
# seeds of 10,002,432 env steps (1,628 updates of 6,144: the script trains total_timesteps // batch updates, as
# CleanRL's does, so 10,000,000 would stop 3,712 short of 10 M) on maps/8x8/basesWorkers8x8.xml against its default
# opponents (passiveAI, randomBiasedAI, workerRushAI, lightRushAI), each followed by the held-out evaluation (100
# fresh games against each of the eleven scripted AIs, policy sampled) into DIR/eval.json; with WITH_16X16=1 also one
# seed on maps/16x16/basesWorkers16x16.xml. Resumable: re-running it skips finished runs and evaluations and continues
# an unfinished run from its last checkpoint (every 10 updates, 61,440 steps). Run from the repository root, with `pip
# install -e ".[rl]"`. Variables: OUT (runs/ppo_gridnet), SEEDS ("1 2 3"), STEPS (10002432), THREADS (1; a resumed run
# needs the thread count it started with), WITH_16X16 (0), EVAL_GAMES (100), EXTRA (more training arguments, e.g.
# "--num-envs 48"; none by default).
set -euo pipefail

OUT=${OUT:-runs/ppo_gridnet}
SEEDS=${SEEDS:-"1 2 3"}
STEPS=${STEPS:-10002432}
THREADS=${THREADS:-1}
WITH_16X16=${WITH_16X16:-0}
EVAL_GAMES=${EVAL_GAMES:-100}
read -r -a EXTRA_ARGS <<< "${EXTRA:-}"
PPO=examples/ppo_gridnet.py

run() {  # run DIR ARGS...: train DIR (or continue it), then evaluate it
  local dir=$1
  shift
  if [ ! -f "$dir/agent.pt" ]; then
    if [ -f "$dir/checkpoint.pt" ]; then
      nice -n 10 python "$PPO" --resume "$dir" --threads "$THREADS" >> "$dir/train.log" 2>&1
    else
      mkdir -p "$dir"
      nice -n 10 python "$PPO" "$@" "${EXTRA_ARGS[@]}" --total-timesteps "$STEPS" --threads "$THREADS" --out "$dir" \
        > "$dir/train.log" 2>&1
    fi
  fi
  if [ -f "$dir/agent.pt" ] && [ ! -f "$dir/eval.json" ]; then  # a finished run only
    nice -n 10 python "$PPO" --eval "$dir" --eval-games "$EVAL_GAMES" --threads "$THREADS" > "$dir/eval.log" 2>&1
  fi
}

for seed in $SEEDS; do
  run "$OUT/8x8_seed_$seed" --seed "$seed" --map maps/8x8/basesWorkers8x8.xml
done
if [ "$WITH_16X16" = 1 ]; then
  run "$OUT/16x16_seed_1" --seed 1 --map maps/16x16/basesWorkers16x16.xml
fi
