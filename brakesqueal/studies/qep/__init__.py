"""CEA of a model given by its system matrices (``brakesqueal qep``): the matrix files
(``files``: .mat, .npz, MatrixMarket) and the runner (``run``)."""

__all__ = ["files", "run"]
