"""The paper's artefacts from many runs: tables, figures and the reproduction report.

What was run, and where it lives, is :mod:`mpac.plan` (the sweeps); this package reads it, every
run folder through :func:`mpac.report.runs.read_run`.

- :mod:`.claims` declares the paper's claims: quoted sentences and the checks that judge them;
- :mod:`.verdicts` computes every measure, state and verdict (``claims.json``); :mod:`.study`
  the same under each alternative reading (``robustness.json``);
- :mod:`.render` and ``templates/`` word them; :mod:`.report` writes the report;
- :mod:`.stats`, :mod:`.scores`: the bootstrap, rliable's metrics and the paired test;
- :mod:`.table`, :mod:`.figures`, :mod:`.aggregate`: Table 1, the figures, the ALE aggregate.

``python -m mpac.report --help`` lists the commands the workflow calls.
"""
