# The paper's settings with 100 repetitions instead of 10; bands show 95 % confidence
# intervals of the mean instead of +-1 std.  Its claims are committed in figures/repetitions100/.
runs: 100
band: ci
