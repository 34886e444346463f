"""The JSON documents of the commands, one module per document kind (each the one home of its keys).

``allocation`` (``allocate --json``), ``certification`` (``certify-trajectory --json``, and ``run``'s
``certification`` part), ``feasible_set`` (``feasible-set compute --json``), ``compare`` (``compare --json``),
``check_design`` (``check-design --json``) and ``run`` (``run --json``). The simulation's document is
:func:`smqtool.report.simulation.outputs.metrics_doc`. Each builds plain dicts from result objects
(never NaN or Infinity: :mod:`smqtool.report.serialize`); the command prints them.
"""
