"""The paper's artefacts from many runs (planned by :mod:`mpac.plan`): the claims declared in
``claims.yaml`` (:mod:`.claims`) and computed by :mod:`.verdicts` (``claims.json``), the study
under each reading of ``readings.yaml`` (:mod:`.study`), worded by ``templates/`` (:mod:`.render`)
into the report (:mod:`.report`); :mod:`.stats` and :mod:`.scores` the statistics; :mod:`.table`,
:mod:`.figures`, :mod:`.aggregate` Table 1, the figures, the ALE aggregate. ``python -m
mpac.report --help`` lists the commands the workflow calls.
"""
