"""3D finite-element modal models of discs, tophats and the pin (thesis Ch. 3, Sec. 4.2).

geometry  - materials, thesis models, structured r-z cross-section meshes
fourier   - axisymmetric-harmonic reduction (one cross-section per Fourier order)
solid     - full 3D hex20 (scikit-fem) models and sparse shift-invert eigen-solution
eigen     - sparse eigen-solver backends (SuperLU, CHOLMOD, PARDISO) and the block Krylov method
disc3d    - the Ch. 4 disc in full 3D against the Fourier reduction, canonical double modes
ch4       - the Ch. 4 disc and pin as cached modal data
identify  - the 11 nodal variables, Fourier order, primary set (Sec. 3.3.3-3.4.6.3)
families  - AutoMAC (eq. 3.5) and mode families (Sec. 3.4.6.2)
tables    - Tables 3.1-3.4 layout and comparison with the thesis
export    - modal data of the FE models for the pin-on-disc system
pad3d     - a brake pad (friction layer on a steel backplate), hex20, its supports and contact grid
pad_mesh  - the pad's outline, layers and hex20 mesh
layered   - two-layer hex20 assembly (per-element materials)

Figures: :mod:`brakesqueal.reports.fe_plots`; the report run: :mod:`brakesqueal.studies.model.fe_report`.
"""

__all__ = [
    "ch4",
    "disc3d",
    "eigen",
    "export",
    "families",
    "fourier",
    "geometry",
    "identify",
    "layered",
    "pad3d",
    "pad_mesh",
    "solid",
    "tables",
]
