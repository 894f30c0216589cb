"""Analysis of the linear and nonlinear pin-on-disc models (thesis Ch. 4, 5, 7): complex
eigenvalue analysis (``cea``), the affine contact model and stability maps (``affine``,
``maps``, ``map_result``, ``map_tracking``, ``map_reference``), mode tracking
(``tracking``), energy flow (``energy``), signals and ODS of time histories (``signals``,
``ods``), contact-parameter identification (``identify``, ``identify_model``,
``identify_damping``), FRFs, modal parameter extraction and model updating (``frf``,
``modal_extraction`` with its LSFD and pole refinement in ``modal_lsfd``, ``updating``,
``updating_law``). Works on models (assembly), never on a scenario or the FMUs."""

__all__ = [
    "affine",
    "cea",
    "energy",
    "frf",
    "identify",
    "identify_damping",
    "identify_model",
    "map_reference",
    "map_result",
    "map_tracking",
    "maps",
    "modal_extraction",
    "ods",
    "signals",
    "tracking",
    "updating",
    "updating_law",
]
