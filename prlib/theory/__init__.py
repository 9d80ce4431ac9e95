"""Sec. 5.2: the theory of Policy Reuse as measurable quantities.

* :mod:`~prlib.theory.definitions`  Definitions 6-8, Eq. 5 and its asymmetry, the
  symmetry of delta-similarity, the delta-Basis-Library, Eq. 7's eta, Eq. 8 and
  Theorem 2's level: functions of measured gains.
* :mod:`~prlib.theory.planning`     W*_Omega: a planning model, value iteration, and
  bounds on W* (a valid one and the naive shortest-path value).
* :mod:`~prlib.theory.estimators`   the gains those compare, run in the engine: a fixed
  policy's gain, the reuse gain W_ij (Definition 4) and its replicate, and the eta
  the noise of a reference alone costs.

The measurements of notebook 05 that use them are
:mod:`prlib.paper.experiments.sec52_theory`; the verdicts :mod:`prlib.paper.claims.sec52`.
"""
from .definitions import (BasisCheck, asymmetry, basis_levels, check_eta, delta_similar,
                          delta_similar_to_library, goal_states, is_basis_library, optimality,
                          proper_execution, reuse_distance, similarity_asymmetry, theorem2_level,
                          theorem3_bound, theorem3_runs)
from .estimators import (Replicate, distance_asymmetry, eta_exact_estimator, policy_gain,
                         replicate_pairs, replicated_estimate, reuse_gain_matrix, reuse_gains,
                         runs_per_pair)
from .planning import (OptimalGain, bfs_bound, bfs_distances, gain_upper_bound, min_moves,
                       optimal_gain, transition_model, value_iteration)

__all__ = [
    "BasisCheck", "asymmetry", "basis_levels", "check_eta", "delta_similar", "delta_similar_to_library",
    "goal_states", "is_basis_library", "optimality", "proper_execution", "reuse_distance",
    "similarity_asymmetry", "theorem2_level", "theorem3_bound", "theorem3_runs",
    "Replicate", "distance_asymmetry", "eta_exact_estimator", "policy_gain", "replicate_pairs",
    "replicated_estimate", "reuse_gain_matrix", "reuse_gains", "runs_per_pair",
    "OptimalGain", "bfs_bound", "bfs_distances", "gain_upper_bound", "min_moves", "optimal_gain",
    "transition_model", "value_iteration",
]
