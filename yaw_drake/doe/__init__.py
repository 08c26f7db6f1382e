"""The yaw-kick investigation: designs of experiments over tolerances, run on Dask, resumable.

A study is data (``yaw_drake/data/studies/*.yaml``, ``doe.study``); ``doe.plan`` turns it into
checked runs; ``doe.execute`` runs them on a Dask cluster, each finished run written to the
study's results store (``doe.store``) as it lands; ``doe.report`` analyses (``doe.analysis``)
and plots (``plots.doe``); ``doe.compare`` sets two studies of one design side by side (the
closed-loop answer); ``doe.screening`` one study on the simplified plant beside the full linkage
(the screening error). Command line: ``yaw-drake doe`` (``doe.command``).
"""
