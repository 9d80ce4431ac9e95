"""The reproduction of Fernández & Veloso (2013), on top of the algorithms of :mod:`prlib`.

* :mod:`prlib.paper.config`: every setting of a run (the algorithms' sections of
  :mod:`prlib.settings`, the notebooks' own), read from ``params/*.yaml`` or a notebook;
* :mod:`prlib.paper.experiments`: the cached, seeded runs behind each figure, one module a
  paper section;
* :mod:`prlib.paper.claims`: each claim as data, its rule and its verdict;
* :mod:`prlib.paper.plots`: the figures;
* :mod:`prlib.paper.reproduce`, :mod:`prlib.paper.report`: ``make reproduce``, ``make report``.

Nothing in :mod:`prlib` outside this package imports it.
"""
