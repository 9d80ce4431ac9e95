# The paper's settings (Fernández & Veloso 2013), one key per field of prlib.paper.config.Config.
# Every notebook's parameters cell is this file; papermill overrides from other files.
# -- every experiment
seed: 2013               # root of every named random stream (ours; the paper gives none)
runs: 10                 # repetitions (Sec. 6, 6.3: "executed 10 times")
band: std                # bands: +-1 std over runs, as the paper ("ci": 95 % CI of the mean)
map: office              # the domain: the office of Fig. 1 (a shipped map's name or a map file)
# -- Q-learning (Sec. 6.3)
alpha: 0.05              # learning rate
gamma: 0.95              # discount of Eq. 1 and of the Q update
episodes: 2000           # K, episodes per task
horizon: 100             # H, the most actions of an episode
# -- exploration strategies of Fig. 2 (Sec. 6)
eps_step: 0.0005         # epsilon (probability of the greedy action) from 0, + this per episode
tau_step: 5.0            # Boltzmann tau from 0, + this per episode
# -- pi-reuse (Table 1, Sec. 6.1) and PRQ-Learning (Table 2, Sec. 6.1)
psi: 1.0                 # psi: the past policy's probability at the first step, h of 1
nu: 0.95                 # upsilon: psi_h is psi * nu**(h-1) at the h-th step, h from 1 to H
tau0: 0.0                # tau of Eq. 4 at the start (P ∝ exp(tau W): larger is greedier)
dtau: 0.05               # ... and its increment per episode
# -- readings of the choices the paper leaves open (docs/readings.md)
wall: path               # a wall blocks a move whose path crosses it ("endpoint": only its end cell)
gain: h-1                # a goal on the h-th action gains gamma**(h-1) ("h": gamma**h)
nu_sec63: 0.95           # upsilon in Sec. 6.3 (the text prints 0.05)
w_omega: running         # W_Omega in Eq. 4 and 6: Table 2's running mean ("greedy": the greedy gain)
w_window: 100            # greedy W_Omega in Eq. 4: episodes of its window (ours)
w_eval_episodes: 500     # greedy W_Omega in Eq. 6: episodes of its evaluation (ours)
eq4: sample              # Eq. 4 chooses by drawing from P ("argmax": its largest, ties at random)
first_task: egreedy      # PLPR's first task, met with an empty library, is learned with this
noise: xy                # Sec. 6's noise on both coordinates with the move ("along", "after": two stages)
curve: window            # a curve read as a window's mean gain ("running": Eq. 1 up to the episode)
scratch_schedule: per-task  # Fig. 9(b): epsilon, tau restart with each task ("continued" over the sequence)
starts: free             # an episode starts in a free cell ("room": a room cell)
policy_ties: first       # a stored greedy policy takes the first tied action ("random": one at random)
# -- notebook 01 (Fig. 2)
window: 20               # moving average of Fig. 2's curves, episodes (ours)
# -- notebook 02 (Fig. 3)
measure_runs: 20000      # one-episode runs measured per step of Fig. 3 (ours)
# -- notebook 03 (Sec. 6.2, Figs. 4, 5): the past policies and the PRQ measurements (ours)
past_episodes: 50000     # epsilon-greedy episodes per run that learn each past policy
past_runs: 10            # runs per past task; the best greedy policy is kept
past_eval_episodes: 20000  # episodes of each evaluation of a candidate past policy
past_check_episodes: 200000  # a longer learning, to see how far from the best they are
past_check_runs: 4       # runs of that longer learning
greedy_eval_episodes: 1000   # episodes per run of the greedy evaluation of a Q (Fig. 5)
checkpoints: [50, 100, 200, 300, 400, 500, 750, 1000, 1500, 2000]  # episodes of those evaluations
lockin_runs: 100         # runs of L3 that count how often Pi_Omega is locked out
nu_alt: 0.05             # upsilon of Fig. 4's sensitivity panel (the value Sec. 6.3 prints)
prq_window: 50           # moving average of Fig. 4's curves, episodes
# -- notebook 04 (Sec. 6.3, Figs. 6-9)
n_tasks: 50              # tasks of the distribution of Fig. 6 (Sec. 6.3)
task_seed: 2013          # seed of their goal cells (the paper does not list them; ours)
deltas: [0.0, 0.25, 0.5, 0.75, 1.0]  # delta of Eq. 6 (Sec. 6.3)
strategies: [random, 1-greedy, egreedy, boltzmann]  # from-scratch strategies of Fig. 9(b)
shown_execution: 0       # the execution drawn in Fig. 8 (fixed before looking: the first)
# -- notebook 05 (Sec. 5.2, Theorems 1-3; all ours)
theory_deltas: [0.25, 0.5, 0.75]  # the libraries whose theorems are checked
n_held_out: 15           # new tasks for Theorem 3
optimal_episodes: 10000  # episodes of each W* estimate
model_samples: 400       # Monte Carlo samples per cell and action of the planning model
replicate_pairs: 150     # reuse-gain pairs estimated twice, for its noise
confirm: 500             # episodes of a re-estimate with a one-episode theta
learn_runs: 4            # K-episode runs per re-estimate of W_max
theory_eval_episodes: 2000  # episodes of the greedy evaluation of a learned policy
z: 2.0                   # a violation of Definition 8 counts beyond z standard errors
# -- notebook 05, "Where the premises hold" (make premises; ours): C14, C15 on other settings
premise_episodes: [2000, 10000]         # K in the office: the paper's, then 5x (50000: beyond the budget)
premise_maps: [fourrooms]               # smaller maps: four-rooms (Sutton, Precup & Singh 1999), 104 cells
premise_map_episodes: [2000, 10000]     # K on the smaller maps (K of 2000 may suffice there)
# -- notebook 07 (beyond the paper: GPI on PLPR's libraries; all ours)
gpi_deltas: [0.25, 1.0]  # the libraries of notebook 04 that are reused
gpi_held_out: 20         # new tasks: room cells that are no goal of the 50
gpi_screen_episodes: 500 # Monte Carlo episodes of each library policy on each new task
gpi_eval_episodes: 2000  # episodes of each evaluation without learning
gpi_early: 100           # the first episodes of a learning curve
gpi_window: 50           # moving average of Fig. B2's curves, episodes
