# A few seconds per notebook, for quick iteration: same code paths, tiny scale.
runs: 2
episodes: 200
horizon: 100
alpha: 0.05
gamma: 0.95
seed: 2013
band: std           # bands around mean curves: +-1 std over runs (as the paper)
