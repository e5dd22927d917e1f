"""Global assembly with a sparsity pattern computed once per model.

The element sets' DOF maps fix where every entry of every element matrix lands in the global
CSR matrix.  `SparsePattern` works that out once (the costly part: sorting ~1e7 index pairs) and
afterwards re-assembles with one `np.bincount` per matrix, which measured ~15x cheaper than
building COO triplets and converting them every Newton iteration (see MEASURED.md, Assembly).

The pattern always contains the full diagonal, so Dirichlet conditions can be imposed by
zeroing rows and columns and writing the diagonal without ever changing the pattern.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp


class SparsePattern:
    """CSR pattern of sum_e P_e^T K_e P_e for a fixed list of element DOF maps."""

    def __init__(self, dof_maps: list[np.ndarray], n_dofs: int):
        self.n_dofs = int(n_dofs)
        rows, cols = [], []
        for dofs in dof_maps:
            dofs = np.asarray(dofs, dtype=np.int64)
            n_edof = dofs.shape[1]
            rows.append(np.repeat(dofs, n_edof, axis=1).ravel())
            cols.append(np.tile(dofs, (1, n_edof)).ravel())
        diag = np.arange(self.n_dofs, dtype=np.int64)
        rows.append(diag)
        cols.append(diag)
        key = np.concatenate(rows) * self.n_dofs + np.concatenate(cols)
        unique_keys, inverse = np.unique(key, return_inverse=True)
        self.nnz = unique_keys.size
        self.row = (unique_keys // self.n_dofs).astype(np.int64)
        self.col = (unique_keys % self.n_dofs).astype(np.int64)
        self.indptr = np.zeros(self.n_dofs + 1, dtype=np.int64)
        np.cumsum(np.bincount(self.row, minlength=self.n_dofs), out=self.indptr[1:])
        self.indices = self.col.copy()
        # scatter positions of every element-matrix entry, one slice per element set
        self._scatter = []
        start = 0
        for dofs in dof_maps:
            size = np.asarray(dofs).shape[0] * np.asarray(dofs).shape[1] ** 2
            self._scatter.append(inverse[start : start + size])
            start += size
        self.diagonal_position = inverse[start : start + self.n_dofs]
        # the upper triangle (for symmetric solvers) and, for each of its entries, where its
        # mirror (j, i) sits in the full pattern
        upper = self.row <= self.col
        self.upper_positions = np.flatnonzero(upper)
        mirror_key = self.col[upper] * self.n_dofs + self.row[upper]
        self.upper_mirror_positions = np.searchsorted(unique_keys, mirror_key)
        self.upper_indptr = np.zeros(self.n_dofs + 1, dtype=np.int64)
        np.cumsum(np.bincount(self.row[upper], minlength=self.n_dofs), out=self.upper_indptr[1:])
        self.upper_indices = self.col[upper].copy()

    def assemble_matrix_data(self, element_matrices: list[np.ndarray]) -> np.ndarray:
        """CSR data array of the global matrix from per-set (n_elem, n_edof, n_edof) arrays."""
        data = np.zeros(self.nnz)
        for scatter, ke in zip(self._scatter, element_matrices):
            if scatter.size:
                data += np.bincount(scatter, weights=np.asarray(ke).ravel(), minlength=self.nnz)
        return data

    def matrix(self, data: np.ndarray) -> sp.csr_matrix:
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n_dofs, self.n_dofs))

    def symmetric_upper(self, data: np.ndarray) -> sp.csr_matrix:
        """Upper triangle of (K + K^T) / 2 as CSR (the form symmetric direct solvers take)."""
        upper = 0.5 * (data[self.upper_positions] + data[self.upper_mirror_positions])
        return sp.csr_matrix((upper, self.upper_indices, self.upper_indptr), shape=(self.n_dofs, self.n_dofs))

    def dirichlet_data(self, data: np.ndarray, constrained: np.ndarray, diagonal_value: float) -> np.ndarray:
        """Data with the rows and columns of `constrained` (bool mask) zeroed and their diagonal set."""
        keep = ~(constrained[self.row] | constrained[self.col])
        out = np.where(keep, data, 0.0)
        out[self.diagonal_position[constrained]] = diagonal_value
        return out


def assemble_vector(dof_maps: list[np.ndarray], element_vectors: list[np.ndarray], n_dofs: int) -> np.ndarray:
    """Global vector sum_e P_e^T f_e from per-set (n_elem, n_edof) arrays."""
    out = np.zeros(n_dofs)
    for dofs, fe in zip(dof_maps, element_vectors):
        if np.size(dofs):
            out += np.bincount(np.asarray(dofs).ravel(), weights=np.asarray(fe).ravel(), minlength=n_dofs)
    return out
