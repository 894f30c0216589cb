"""FMI 2.0 slave plumbing: the model description of the brakesqueal FMUs
(:class:`DescriptionMixin`, a base of ``python_slaves/_fmi2.py``'s ``Fmi2Slave``): a
standard-conforming ModelStructure (outputs and their dependencies as InitialUnknowns, which
pythonfmu 0.7.0 does not write), the DefaultExperiment, and each parameter's unit and bounds from
the parameter schema (``brakesqueal/schema.py``)."""

from __future__ import annotations

import re
from xml.etree.ElementTree import SubElement

from pythonfmu import Fmi2Causality

from .slave_derivatives import COMPLIANCE_STEP

__all__ = ["DescriptionMixin"]


class DescriptionMixin:
    """The model description and the schema's units and bounds of the parameters."""

    # model description ---------------------------------------------------------------
    def to_xml(self, model_options=None):
        from pythonfmu import DefaultExperiment

        from brakesqueal.cosim import metadata

        start, stop, step = metadata.experiment_of(self.modelName)
        self.default_experiment = DefaultExperiment(start_time=start, stop_time=stop, step_size=step)
        root = super().to_xml(model_options or {})
        structure = root.find("ModelStructure")
        for child in list(structure):
            structure.remove(child)
        index = {v.name: i + 1 for i, v in enumerate(self.vars.values())}
        outputs = [v for v in self.vars.values() if v.causality == Fmi2Causality.output]
        if outputs:
            node = SubElement(structure, "Outputs")
            for v in outputs:
                SubElement(node, "Unknown", self._unknown(index, v.name))
            init = SubElement(structure, "InitialUnknowns")
            for v in outputs:
                SubElement(init, "Unknown", self._unknown(index, v.name))
        codes = {name: (lo, hi) for name, (_kind, lo, hi) in self._choices.items()}
        return metadata.decorate(
            root,
            {**self.parameter_bounds(), **self._input_bounds, **codes},
            bool(self._rates),
            self.provides_directional_derivative,
            self.parameter_units(),
        )

    # bounds from the parameter schema -------------------------------------------------
    #: tables whose parameter names are this FMU's plain variable names (first match wins); a
    #: variable ``section.key`` is the scenario key (brakesqueal.scenario.SECTIONS), and
    #: ``[prefix]friction.<law>.<key>`` the friction law's parameter
    schema_tables: tuple = ()

    #: variable (array: without ``[k]``) -> Param, for variables named other than their key
    schema_of: dict = {}

    #: variable -> Param with this FMU's tighter bounds (checked before the unit is built)
    caps: dict = {}

    def param_of(self, name: str):
        """The :class:`~brakesqueal.schema.Param` of parameter variable ``name``, or None."""
        from brakesqueal.components.friction import FRICTION_PARAMS
        from brakesqueal.scenario import SECTIONS

        base = re.sub(r"\[\d+\]$", "", name)
        if base in self.caps:
            return self.caps[base]
        if base in self.schema_of:
            return self.schema_of[base]
        if base == "compliance_step":
            return COMPLIANCE_STEP
        parts = base.split(".")
        if len(parts) >= 3 and parts[-3] == "friction" and parts[-2] in FRICTION_PARAMS:
            table = FRICTION_PARAMS[parts[-2]]
            return table[parts[-1]] if parts[-1] in table else None
        if len(parts) == 2:
            table = SECTIONS.get(parts[0])
            return table[parts[1]] if table is not None and parts[1] in table else None
        for table in self.schema_tables:
            if base in table:
                return table[base]
        return None

    def parameter_units(self) -> dict:
        """Parameter -> unit of its schema Param (Real parameters with a Param)."""
        out = {}
        for v in self.vars.values():
            if v.causality == Fmi2Causality.parameter and type(v).__name__ == "Real":
                param = self.param_of(v.name)
                if param is not None:
                    out[v.name] = param.unit
        return out

    def parameter_bounds(self) -> dict:
        """Parameter -> (min, max) of every Real / Integer parameter with a schema Param
        (:meth:`~brakesqueal.schema.Param.fmi_bounds`); choices are coded separately."""
        out = {}
        for v in self.vars.values():
            if (
                v.causality != Fmi2Causality.parameter
                or v.name in self._choices
                or type(v).__name__ not in ("Real", "Integer")
            ):
                continue
            param = self.param_of(v.name)
            if param is None:
                continue
            lo, hi = param.fmi_bounds()
            if lo is not None or hi is not None:
                out[v.name] = (lo, hi)
        return out

    def _unknown(self, index: dict, name: str) -> dict:
        deps = self._dependencies.get(name, ())
        attrib = {"index": str(index[name]), "dependencies": " ".join(str(index[d]) for d in deps)}
        if deps:
            attrib["dependenciesKind"] = " ".join("dependent" for _ in deps)
        return attrib
