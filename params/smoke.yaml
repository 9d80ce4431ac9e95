# The same code paths at a tiny scale, for quick iteration (make smoke: 92 s on a fresh clone,
# numba's compilation included; the times of each notebook go to build/smoke/timings.json).
runs: 2
episodes: 200
past_episodes: 2000
past_runs: 2
past_eval_episodes: 400
past_check_episodes: 4000
past_check_runs: 2
greedy_eval_episodes: 100
checkpoints: [50, 100, 200]
lockin_runs: 4
measure_runs: 500
n_tasks: 15
optimal_episodes: 400
model_samples: 20
replicate_pairs: 20
confirm: 50
learn_runs: 2
theory_eval_episodes: 100
n_held_out: 3
gpi_held_out: 3
gpi_screen_episodes: 50
gpi_eval_episodes: 100
