"""The design-review report (``reliefsim report``) and the parameter table it shares.

* :func:`reliefsim.report.parameters.parameter_rows`: every resolved scenario
  parameter in SI and US units;
* :func:`reliefsim.report.writer.write_report`: ``report.md`` with PNGs and a
  self-contained ``report.html`` (images embedded).
"""
