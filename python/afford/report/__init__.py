"""Reports: the tables, figures, Markdown and HTML of afford's results, in one home. The runners
(``afford.learning.runner``, ``afford.execution``, ``afford.experiments``, ``afford.reproduce``)
run the work and hand their results here; ``afford.docs`` writes these into the README and the
documentation site. Nothing here runs a simulation or learns.

* ``learning``: ``afford learn``'s tables, pictures and report folder;
* ``navigation``: ``afford navigate``'s trajectories, video and tables;
* ``evaluation``: ``afford evaluate``'s table and pictures per room;
* ``experiments``: ``afford experiment``'s pictures and tables;
* ``reproduction``: ``afford reproduce``'s report, as Markdown and HTML.
"""
