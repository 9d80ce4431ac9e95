# The paper's settings with 100 repetitions instead of 10; bands show 95%
# confidence intervals of the mean instead of +-1 std.
runs: 100
episodes: 2000
horizon: 100
alpha: 0.05
gamma: 0.95
seed: 2013
band: ci
