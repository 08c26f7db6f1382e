"""The discrepancy workflow (docs/interfaces.md ``synth`` and ``diagnose``).

``synth`` hides effects of the vocabulary in "measured" data from the truth model; ``diagnose``
simulates the baseline with the measured inputs, localizes where the gap stands above noise
and nuisance, says which candidates the channels present cannot separate, fits each effect of
the library at each location the model has for it, decides (``named`` / ``none`` /
``unexplained``), adds what it named and shows the gap shrink.

Modules, in the order the workflow uses them:

* ``effects``: the one table of the effect library: effect -> locations -> the scenario
  switch (``--set`` strings) that inserts it, with its parameters, units and bounds;
* ``nuisance``: the seeded nuisance differences of ``synth --perturb`` and the sensor model
  (scale, bias, lag, noise, quantization);
* ``synth``: truth scenario + sensors -> a CSV record;
* ``driving``: a record -> the baseline scenario driven by its inputs and conditions;
* ``evaluate``: one model variant run on a record's grid (the Dask task);
* ``residuals``: residuals, noise, the gap metric, windows and regimes, whiteness;
* ``isolability``: which candidates the channels present can separate, from the library;
* ``fitting``: screening, bounded fits, profile intervals, identifiability;
* ``decide``: thresholds, the verdict, ambiguity sets;
* ``workflow``: the whole diagnosis (iteration, backward pass, several files);
* ``result``: what it found (``DiagnosisResult``), all the report, the suite and the CLI read;
* ``report``: report.json, augmented_scenario.yaml, the summary; plots in
  ``yaw_drake.plots.diagnosis``;
* ``suite``, ``calibrate``, ``demo``: the diagnosis suite, the threshold calibration, the
  ``make run`` demonstration.
"""
