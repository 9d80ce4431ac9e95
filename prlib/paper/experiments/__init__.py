"""The paper's experiments, one module per notebook.  Each owns its protocol
(tasks, runs, readings), its cache key, its named random streams and its
typed result (:mod:`prlib.paper.experiments.base`):

* :mod:`~prlib.paper.experiments.sec6_baselines`  notebook 01, Sec. 3 and 6 (Figs. 1, 2)
* :mod:`~prlib.paper.experiments.sec61_pi_reuse`  notebook 02, Sec. 6.1 (Fig. 3)
* :mod:`~prlib.paper.experiments.sec62_prq`       notebook 03, Sec. 6.2 (Figs. 4, 5)
* :mod:`~prlib.paper.experiments.sec63_plpr`      notebook 04, Sec. 6.3 (Figs. 6-9)
* :mod:`~prlib.paper.experiments.sec52_theory`    notebook 05, Sec. 5.2 (Theorems 1-3)
* :mod:`~prlib.paper.experiments.factorial`       notebook 06, the full factorial over the readings (``make readings``)
* :mod:`~prlib.paper.experiments.beyond_gpi`      notebook 07, beyond the paper: GPI on PLPR's libraries
* :mod:`~prlib.paper.experiments.beyond_structure` notebook 08, beyond the paper: structure on four maps,
  bandit rules against Eq. 4, PLPR's cost
"""
