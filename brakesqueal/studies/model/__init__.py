"""The model itself, not run: the thesis FE models' modal report (``fe_report``,
``brakesqueal fe-modes``) and the Modelica export of a scenario (``modelica_export``,
``brakesqueal export-modelica``)."""

__all__ = ["fe_report", "modelica_export"]
