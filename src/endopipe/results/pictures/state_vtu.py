"""Reading a state VTU (`endopipe.job.vtu.write_state_vtu`): nodes, displacements, the cells of
every type with their region and cell fields, and the labels of the run a file belongs to."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from endopipe.names import REGION_IDS

STRAIN_FIELDS = ("eps1_log_max", "eps3_log_min")
SHEAR_FIELD = "shear_strain_xz_abs_max"
FIELD_DESCRIPTIONS = {
    "eps1_log_max": "largest principal log strain (element max)",
    "eps3_log_min": "smallest principal log strain (element min)",
    SHEAR_FIELD: "shear strain |γxz| (element max)",
}
FIELD_UNITS = {"eps1_log_max": "logarithmic strain, -", "eps3_log_min": "logarithmic strain, -",
               SHEAR_FIELD: "rad", "J": "-", "force_pN": "pN", "strain": "-"}


@dataclass
class VtuCells:
    """One VTU state: nodes, displacements and the cells of every type with their region and fields."""

    path: Path
    x0: np.ndarray  # (n, 3) reference coordinates, um
    u: np.ndarray  # (n, 3) displacement, um
    blocks: list  # [(cell type, conn (m, k), region (m,), {field: (m,) values})]

    @property
    def fields(self) -> list[str]:
        names = []
        for _t, _c, _r, data in self.blocks:
            names += [k for k in data if k not in names]
        return names

    def positions(self, deformed: bool = True) -> np.ndarray:
        return self.x0 + self.u if deformed else self.x0

    def cells(self, regions, types) -> tuple[str | None, np.ndarray, dict]:
        """Cells of the given region ids among blocks of the given types: (type, conn, fields).

        All selected cells must share one type (e.g. all tetra10); type None if there are none.
        """
        regions = np.atleast_1d(regions)
        chosen = []
        for ctype, conn, region, data in self.blocks:
            if ctype in types:
                sel = np.isin(region, regions)
                if sel.any():
                    chosen.append((ctype, conn[sel], region[sel], {k: v[sel] for k, v in data.items()}))
        if not chosen:
            return None, np.zeros((0, 0), dtype=np.int64), {"region": np.zeros(0, dtype=int)}
        kinds = {c[0] for c in chosen}
        if len(kinds) > 1:
            raise ValueError(f"{self.path}: regions {regions.tolist()} mix cell types {sorted(kinds)}; "
                             "expected one type per set")
        fields = {"region": np.concatenate([c[2] for c in chosen])}
        for k in chosen[0][3]:
            fields[k] = np.concatenate([c[3][k] for c in chosen])
        return chosen[0][0], np.concatenate([c[1] for c in chosen]), fields

    def tets(self, regions) -> tuple[np.ndarray, dict]:
        _t, conn, fields = self.cells(regions, ("tetra", "tetra10"))
        return conn, fields

    def field(self, name: str, regions) -> np.ndarray:
        """Per-element values of cell field `name` on the tetrahedra of `regions` (ValueError if absent)."""
        if name not in self.fields:
            raise ValueError(f"{self.path}: cell field {name!r} is not in the file; it has: "
                             f"{', '.join(f for f in self.fields if f != 'region')}")
        _conn, fields = self.tets(regions)
        return np.asarray(fields[name], float)


def read_vtu(vtu_path) -> VtuCells:
    """Read a state VTU (see `endopipe.job.vtu`): every cell block with its ``region`` and cell fields."""
    import meshio

    path = Path(vtu_path)
    if not path.is_file():
        raise FileNotFoundError(f"no VTU file at {path}")
    mesh = meshio.read(path)
    x0 = np.asarray(mesh.points, float)
    if "displacement_um" in mesh.point_data:
        u = np.asarray(mesh.point_data["displacement_um"], float).reshape(x0.shape)
    else:
        u = np.zeros_like(x0)
    if "region" not in mesh.cell_data:
        raise ValueError(f"{path}: no cell data 'region' (not a state file written by endopipe.job.vtu)")
    blocks = []
    for i, block in enumerate(mesh.cells):
        n_cells = len(block.data)
        # one value per cell, or one row per cell for multi-component fields (the stress tensor)
        data = {k: (np.asarray(v[i]).ravel() if np.asarray(v[i]).size == n_cells
                    else np.asarray(v[i]).reshape(n_cells, -1))
                for k, v in mesh.cell_data.items() if k != "region"}
        blocks.append((block.type, np.asarray(block.data, np.int64),
                       np.asarray(mesh.cell_data["region"][i]).astype(int).ravel(), data))
    return VtuCells(path, x0, u, blocks)


def cell_points(cells: VtuCells) -> np.ndarray:
    """Reference coordinates of the nodes of the cytoplasm and nucleus tetrahedra (all nodes if none)."""
    conn, _f = cells.tets([REGION_IDS["cytoplasm"], REGION_IDS["nucleus"]])
    return cells.x0[np.unique(conn)] if conn.size else cells.x0


def run_labels(vtu_path, run=None) -> dict:
    """model / case / variant / state of a file .../runs/{model}/{case}/{variant}/{state}.vtu.

    run: (model, case, variant) to use instead of the path's; None entries where neither says.
    """
    p = Path(vtu_path)
    parts = p.resolve().parts
    labels = {"model": None, "case": None, "variant": None, "state": p.stem}
    if run is not None:
        labels.update(zip(("model", "case", "variant"), run))
    elif len(parts) >= 5 and parts[-5] == "runs":
        labels.update(model=parts[-4], case=parts[-3], variant=parts[-2])
    return labels


def title_head(vtu_path, run=None) -> str:
    """The start of a picture's title: the run and state of the file."""
    lab = run_labels(vtu_path, run)
    if lab["model"] is None:
        return f"{Path(vtu_path).name}, {lab['state']} state"
    return f"{lab['model']} / {lab['case']} / {lab['variant']}, {lab['state']} state"
