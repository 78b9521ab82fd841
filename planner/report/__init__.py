"""Reports on plans: Gantt charts (:mod:`planner.report.gantt`).

Drawing needs matplotlib, the ``plots`` extra; computing a chart's rows
does not.
"""

from planner.report.gantt import Bar, Chart, Row, chart_rows, gantt, replay

__all__ = ["Bar", "Chart", "Row", "chart_rows", "gantt", "replay"]
