"""The pin-on-disc system for a plain fixed-step master: the friction interface replaced by
``PredictiveFrictionInterface`` (:mod:`brakesqueal.components.predictive_contact`), which
takes the bodies' modal states and integrates the stiff contact loop itself.

Graph: the drive, disc, pin and vibrometers as in :func:`.system.pin_on_disc_system`; the
disc's and the pin's modal coordinates ``q[k]``, ``dq[k]`` (every slot) go to the
interface's ``disc.q[k]`` ... ``pin.dq[k]``, the drive's speed and load to its ``speed``
and ``static_load``; its mean nodal forces go back to the bodies' force inputs. The nodal
motions are not exchanged. The interface carries the disc's and the pin's parameters
(``disc.*``, ``pin.*``: the scenario keys) so that its copies are the bodies' models.
"""

from __future__ import annotations

from dataclasses import replace

from ..errors import ParameterError
from ..scenario import Scenario
from .metadata import choice_code
from .system import (
    DISC_KEYS,
    PIN_CALIBRATION_KEYS,
    PIN_KEYS,
    FmuSystem,
    Instance,
    friction_parameters,
    pin_on_disc_system,
)

__all__ = ["PREDICTIVE_MODEL", "DISC_SLOTS", "PIN_SLOTS", "predictive_system", "INTERFACES"]

PREDICTIVE_MODEL = "PredictiveFrictionInterface"
DISC_SLOTS, PIN_SLOTS = 64, 32  # modal-coordinate slots of BrakeDisc / BrakePin
INTERFACES = ("direct", "predictive")
_CONTACT = (
    "radius",
    "normal_stiffness_per_length",
    "tangential_stiffness_per_length",
    "normal_damping_per_length",
    "tangential_damping_per_length",
    "inclination_deg",
    "min_reference_speed",
)


def _interface_parameters(sc: Scenario, substep: float) -> dict:
    d, p, c = sc.disc, sc.pin, sc.contact
    params = {k: getattr(c, k) for k in _CONTACT}
    params["face_length"] = p.depth
    params["location"] = choice_code("ContactLocation", c.location)  # documented Integer codes
    params["friction_law"] = choice_code("FrictionLaw", c.friction_law)
    params.update(friction_parameters(sc))  # friction.<law>.<parameter>, structured
    params["substep"] = float(substep)
    params.update({f"disc.{k}": getattr(d, k) for k in DISC_KEYS})
    params["disc.modal_file"] = str(sc._path(d.modal_file).resolve()) if d.modal_file else ""
    params.update({f"pin.{k}": getattr(p, k) for k in PIN_KEYS})
    params["pin.modal_file"] = str(sc._path(p.modal_file).resolve()) if p.modal_file else ""
    for key in PIN_CALIBRATION_KEYS:
        params.update({f"pin.{key}[{k}]": float(v) for k, v in enumerate(getattr(p, key))})
    return params


def predictive_system(sc: Scenario, nodes: int = 13, with_ldv: bool = True, substep: float = 1.25e-6) -> FmuSystem:
    """The scenario's system with the predictive friction interface (tuned disc only).

    Parameters
    ----------
    sc : Scenario
        The scenario (its disc, pin, contact and drive keys).
    nodes : int, optional
        Contact nodes N_c the FMUs are built for (must equal ``contact.nodes``).
    with_ldv : bool, optional
        Include the laser vibrometers.
    substep : float, optional
        The interface's internal sub-step of the contact loop [s] (at most; H / n).

    Returns
    -------
    FmuSystem
        The graph of :func:`.system.pin_on_disc_system` with the interface in place of the
        friction interface and the modal-state connections of the module notes.

    Raises
    ------
    ParameterError
        A mistuned disc (the interface's disc copy is time-invariant) or another node count.
    """
    if sc.disc.mistuning:
        raise ParameterError(
            "disc.mistuning",
            len(sc.disc.mistuning),
            "must be empty for the predictive interface (its disc copy is time-invariant)",
        )
    base = pin_on_disc_system(sc, nodes, with_ldv)
    instances = tuple(
        Instance("contact", PREDICTIVE_MODEL, _interface_parameters(sc, substep)) if i.name == "contact" else i
        for i in base.instances
    )
    conns = [(a, b) for a, b in base.connections if not (a.startswith("contact.") or b.startswith("contact."))]
    conns += [("drive.speed", "contact.speed"), ("drive.load", "contact.static_load")]
    for body, slots in (("disc", DISC_SLOTS), ("pin", PIN_SLOTS)):
        conns += [(f"{body}.{kind}[{k}]", f"contact.{body}.{kind}[{k}]") for kind in ("q", "dq") for k in range(slots)]
    conns += [(f"contact.{kind}[{h}]", f"disc.{kind}[{h}]") for kind in ("f_n", "f_t") for h in range(nodes)]
    conns += [(f"contact.{kind}[{h}]", f"pin.{kind}[{h}]") for kind in ("f_x", "f_y") for h in range(nodes)]
    return replace(base, instances=instances, connections=tuple(conns))
