"""One function per paper figure (``fig2_exploration_baselines`` draws Fig. 2), in one
module per section (:mod:`prlib.paper.plots.sec6` ...), on the shared style of
:mod:`prlib.paper.plots.style`.  Each returns the matplotlib Figure and, given a file ``name``, saves it to the folder
``output`` (relative to the working directory) or, by default, to the run's output
folder (:func:`prlib.paper.paths.output_for`; before it, ``build/session/figures``, printed)."""
from .style import PAPER_STYLE, STRATEGY_COLORS, band, band_kind, draw_map, paper_line, save

from .sec6 import fig1_office_domain, fig2_exploration_baselines, task_label
from .sec61 import fig3_pi_reuse_probabilities
from .sec62 import fig4_prq_libraries, fig5_reuse_gain_and_probabilities
from .sec63 import (fig6_task_distribution, fig7_library_size, fig8_core_policies,
                    fig9_plpr_gain)
from .sec52 import (fig10_reuse_distance, fig11_proper_execution, fig12_theorem3_bound,
                    fig13_premise_shares)

__all__ = ["PAPER_STYLE", "STRATEGY_COLORS", "band", "band_kind", "draw_map", "paper_line", "save",
           "fig1_office_domain", "fig2_exploration_baselines", "task_label", "fig3_pi_reuse_probabilities",
           "fig4_prq_libraries", "fig5_reuse_gain_and_probabilities", "fig6_task_distribution",
           "fig7_library_size", "fig8_core_policies", "fig9_plpr_gain", "fig10_reuse_distance",
           "fig11_proper_execution", "fig12_theorem3_bound", "fig13_premise_shares"]
