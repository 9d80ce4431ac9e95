# The paper's settings (Fernández & Veloso 2013); papermill passes them to every notebook.
runs: 10            # repetitions of every experiment (Sec. 6, 6.3: "executed 10 times")
episodes: 2000      # K, episodes per task (Sec. 6.3)
horizon: 100        # H, the most actions per episode (Sec. 6.3)
alpha: 0.05         # Q-learning learning rate (Sec. 6.3)
gamma: 0.95         # discount of Eq. 1 and of Q-learning (Sec. 6.3)
seed: 2013          # root seed of every experiment (ours; the paper gives none)
band: std           # bands around mean curves: +-1 std over runs (as the paper)
