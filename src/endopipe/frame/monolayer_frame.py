"""The monolayer's frame files: its topology JSON and its mesh (VTU, NPZ, quality JSON), the
counterparts of `frame.topology.write_topology` and `frame.mesh.write_mesh` for the model
`monolayer` (the tiling itself is `frame.monolayer`).

The topology JSON is the tiled cytoskeleton of every cell (what the solver reads) with the one
cell it was tiled from under "unit" (what the mesher embeds).  The mesh is that cell meshed with
periodic lateral faces, at `mesh.monolayer_size_factor` (or `mesh.size_factor`), tiled.
"""
from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np

from endopipe.atomic import write_text, write_with
from endopipe.config.job_estimates import model_size_factor
from endopipe.frame.mesh import MESH_NODE_KINDS, build_mesh, mesh_quality
from endopipe.frame.monolayer import cell_centres_um, periodic_unit, tile_monolayer, tile_topology
from endopipe.frame.topology import build_topology
from endopipe.names import REGION_IDS


def monolayer_section(cfg: dict) -> dict:
    return cfg["geometry"]["monolayer"]


def unit_config(cfg: dict) -> dict:
    """The config the single cell is built from: the monolayer's mesh size factor in place."""
    out = copy.deepcopy(cfg)
    out["mesh"]["size_factor"] = model_size_factor(cfg, "monolayer")
    return out


def monolayer_centres_um(cfg: dict) -> np.ndarray:
    """(n, 2) plan centres of the cells before the elongation: the free patch's 7 or 19, or the
    periodic unit's one."""
    mono = monolayer_section(cfg)
    if mono["boundary"] == "periodic":
        return np.zeros((1, 2))
    return cell_centres_um(int(mono["rings"]), float(cfg["geometry"]["flat"]["edge_um"]))


def monolayer_topology(cfg: dict) -> dict:
    """The tiled topology dict, the unit cell's under "unit"."""
    mono = monolayer_section(cfg)
    shape = mono["cell_shape"]
    unit = build_topology(shape, cfg).to_dict()
    centres = monolayer_centres_um(cfg)
    tiled = tile_topology(unit, centres, float(mono["elongation"]))
    tiled["unit"] = unit
    tiled["paper_counts"] = unit.get("paper_counts", {})
    return tiled


def write_monolayer_topology(cfg: dict, out_json, out_png=None) -> dict:
    """Write the monolayer's topology JSON (and the unit cell's picture); return the dict."""
    data = monolayer_topology(cfg)
    out_json = Path(out_json)
    out_json.parent.mkdir(parents=True, exist_ok=True)
    write_text(out_json, json.dumps(data, indent=1) + "\n")
    if out_png is not None:
        from endopipe.frame.geometry import build_geometry
        from endopipe.frame.topology import Topology
        from endopipe.frame.topology_plot import plot_topology

        shape = data["unit_model"]
        plot_topology(Topology.from_dict(data["unit"]), build_geometry(shape, cfg["geometry"]), out_png)
    c = data["counts"]
    print(f"monolayer: {data['cells']} {data['unit_model']} cells; FA {c.get('FA')}, MT {c.get('MT')}, "
          f"AF {c.get('AF')}, IF {c.get('IF')} in all")
    return data


def build_monolayer_mesh(cfg: dict, topology: dict) -> tuple[dict, dict]:
    """(the monolayer's NPZ arrays, the unit cell's mesh quality) for the tiled `topology`."""
    mono = monolayer_section(cfg)
    unit_cfg = unit_config(cfg)
    unit_topo = topology["unit"]
    xyz = np.asarray(unit_topo["nodes"]["coordinates_um"], float)
    mask = np.isin(np.array(unit_topo["nodes"]["kind"], dtype=object), MESH_NODE_KINDS)
    unit_mesh = build_mesh(mono["cell_shape"], unit_cfg, xyz[mask], periodic_sides=True)
    anchors = np.full(len(xyz), -1, np.int64)
    anchors[mask] = unit_mesh.anchor_nodes
    unit_mesh.anchor_nodes = anchors
    edge_um = float(cfg["geometry"]["flat"]["edge_um"])
    if mono["boundary"] == "periodic":
        arrays = periodic_unit(unit_mesh.npz_arrays(), edge_um, float(mono["elongation"]), mono["junction"])
    else:
        arrays = tile_monolayer(unit_mesh.npz_arrays(), int(mono["rings"]), edge_um, float(mono["elongation"]),
                                mono["junction"])
        arrays["boundary"] = np.array("free_patch")
    if len(arrays["anchor_nodes"]) != len(topology["nodes"]["coordinates_um"]):
        raise ValueError("the monolayer topology was built for another number of cells; rebuild the topology")
    arrays["junction_reading"] = np.array(mono["junction"])
    arrays["elongation"] = np.array(float(mono["elongation"]))
    quality = mesh_quality(unit_mesh, unit_cfg)
    quality["monolayer"] = {
        "cells": int(len(arrays["cell_centres_um"])), "cell_shape": mono["cell_shape"], "junction": mono["junction"],
        "boundary": mono["boundary"],
        "elongation": float(mono["elongation"]), "nodes": int(len(arrays["points_um"])),
        "tetrahedra": int(len(arrays["tets"])), "junction_edges": int(len(arrays["junction_cells"])),
        "junction_node_pairs": int(len(arrays["junction_node_a"])),
        "size_factor": float(unit_cfg["mesh"]["size_factor"]),
    }
    quality["wall_seconds"] = unit_mesh.info["wall_seconds"]
    return arrays, quality


def write_monolayer_mesh(cfg: dict, topology_json, out_vtu, out_npz, out_quality) -> dict:
    """Mesh the monolayer; write the VTU (with a `cell_id` cell field), the NPZ and the quality."""
    import meshio

    topology = json.loads(Path(topology_json).read_text(encoding="utf-8"))
    arrays, quality = build_monolayer_mesh(cfg, topology)
    for path in (out_vtu, out_npz, out_quality):
        Path(path).parent.mkdir(parents=True, exist_ok=True)
    order = int(arrays["order"])
    tets, tris = arrays["tets"], arrays["surface_tris"]
    vtu = meshio.Mesh(
        arrays["points_um"],
        [("tetra10" if order == 2 else "tetra", tets), ("triangle6" if order == 2 else "triangle", tris)],
        cell_data={
            "region": [arrays["tet_region"], np.full(len(tris), REGION_IDS["membrane"], np.int32)],
            "face": [np.zeros(len(tets), np.int32), arrays["surface_tri_face"]],
            "cell_id": [arrays["tet_cell"], arrays["surface_tri_cell"]],
        },
    )
    write_with(out_vtu, lambda tmp: meshio.write(tmp, vtu, file_format="vtu"))

    def write_npz(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)

    write_with(out_npz, write_npz)
    write_text(out_quality, json.dumps(quality, indent=2) + "\n")
    return quality
