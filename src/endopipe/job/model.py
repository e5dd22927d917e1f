"""Assemble one cell model (mesh + cytoskeleton + materials + knockout variant) for the solver.

Nodes: the mesh nodes first (their numbering is the mesh's), then the cytoskeleton nodes that
are not mesh nodes (the centrosome and the MT inner nodes), in topology order.  MT nodes carry
rotations (6 DOFs); an MT's FA end rotates freely (pinned), since only that MT acts on the FA
node's rotational DOFs.  The centrosome is held by the 12 MTs only (paper, Section 2: "MTs touch
nothing else").

Element sets (names are used in outputs): "cytoplasm", "nucleus" (neo-Hookean tetrahedra),
"membrane" (cell membrane, plus the actin cortex on the adherent model, as one layered
membrane), "AF" / "AB" / "IF" (tension-only trusses), "MT" (corotational beams).

Variants (paper Section 3.6): hybrid (everything), no_AF (no AFs or ABs), no_MT, no_IF,
no_CSK (continuum and membrane only); their names and the families each removes are
`endopipe.names.VARIANTS` and `REMOVED_FAMILIES`.

Materials come from the config only: the continuum and membrane sets read `materials`, the
filament sets take their sections from `endopipe.job.sections.filament_sections` of the same
section (the topology JSON holds geometry only); `CellModel.sections` holds them.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from endopipe.fem.state import DofMap, State
from endopipe.job.sections import filament_sections
from endopipe.names import REGION_IDS, REMOVED_FAMILIES, VARIANTS


@dataclass
class CellModel:
    name: str
    variant: str
    dofmap: DofMap
    state0: State
    element_sets: list
    mesh: dict
    topology: dict | None
    topology_node: np.ndarray  # global node of every topology node (-1 if not in this variant)
    families: dict = field(default_factory=dict)  # family name -> element set
    sections: dict = field(default_factory=dict)  # family name -> its section (endopipe.job.sections)
    element_cell: dict = field(default_factory=dict)  # monolayer: set name -> (n_elem,) cell of each element
    # u_slave = u_master + (F - I)(X_slave - X_master), `fem.periodic.PeriodicConstraints`: the
    # periodic cell's images (tied) and the monolayer's MT pin joints (`mt_pin_joints`); or None
    constraints: object = None

    @property
    def is_periodic(self) -> bool:
        """The periodic cell (either junction reading): it stands for the infinite layer."""
        return str(self.mesh.get("boundary", "")) == "periodic"

    def without_constraint_slaves(self, nodes: np.ndarray) -> np.ndarray:
        """`nodes` less the constraints' slaves (the periodic images, the MT pin copies): a slave
        moves with its master and is never prescribed."""
        if self.constraints is None:
            return np.asarray(nodes, dtype=np.int64)
        return np.setdiff1d(nodes, self.constraints.slave_nodes)

    @property
    def n_cells(self) -> int:
        """Cells of the model: 1, or the monolayer's."""
        return int(len(self.mesh["cell_centres_um"])) if "cell_centres_um" in self.mesh else 1

    def floating_translation_dofs(self) -> np.ndarray:
        """Translational DOFs of the nodes that are not mesh nodes (centrosome, MT inner nodes), but
        for the copies that `mt_pin_joints` ties to mesh nodes."""
        nodes = self.without_constraint_slaves(np.arange(self.n_mesh_nodes, self.dofmap.n_nodes))
        return self.dofmap.translation_dofs(nodes).ravel()

    @property
    def n_mesh_nodes(self) -> int:
        return int(self.mesh["points_um"].shape[0])

    def face_tris(self, face_name: str) -> np.ndarray:
        """Outer-surface triangles of the face `face_name` (e.g. 'top', 'outer', 'base')."""
        names = {v: int(k) for k, v in json.loads(str(self.mesh["face_names"])).items()}
        if face_name not in names:
            raise KeyError(f"model {self.name!r} has no face {face_name!r}; faces: {', '.join(names)}")
        return self.mesh["surface_tris"][self.mesh["surface_tri_face"] == names[face_name]]

    def face_nodes(self, face_name: str) -> np.ndarray:
        """Mesh nodes on the outer-surface face `face_name`."""
        return np.unique(self.face_tris(face_name))

    def outer_nodes(self) -> np.ndarray:
        return np.unique(self.mesh["surface_tris"])


def load_mesh(npz_path) -> dict:
    with np.load(npz_path, allow_pickle=False) as data:
        return {k: data[k] for k in data.files}


def load_topology(json_path) -> dict:
    return json.loads(Path(json_path).read_text())


def build_cell_model(model: str, cfg: dict, mesh: dict, topology: dict | None, variant: str = "hybrid",
                     quadrature_degree: int | None = None) -> CellModel:
    """Element sets, DOF map and initial state of `model` in knockout `variant`."""
    from endopipe.fem.elements.membrane import MembraneElementSet
    from endopipe.fem.elements.solid import SolidElementSet

    if variant not in VARIANTS:
        raise ValueError(f"unknown variant {variant!r}; choose one of {', '.join(VARIANTS)}")
    removed = set(REMOVED_FAMILIES[variant])
    mat = cfg["materials"]
    sections = filament_sections(mat)
    points = np.asarray(mesh["points_um"], float)
    n_mesh = points.shape[0]

    # --- nodes --------------------------------------------------------------------------------
    topo_node = np.zeros(0, dtype=np.int64)
    extra = np.zeros((0, 3))
    families = {}
    if topology is not None:
        coords = np.asarray(topology["nodes"]["coordinates_um"], float)
        anchor = np.asarray(mesh.get("anchor_nodes", np.full(len(coords), -1)), dtype=np.int64)
        if anchor.size != len(coords):
            raise ValueError(f"mesh anchor_nodes has {anchor.size} entries but the topology {len(coords)} nodes: "
                             "the mesh was built from another topology; rebuild the mesh")
        embedded = anchor >= 0
        if np.any(embedded) and np.max(np.abs(points[anchor[embedded]] - coords[embedded])) > 1e-6:
            raise ValueError("mesh anchor nodes do not sit at the topology's points; rebuild the mesh")
        families = {k: v for k, v in topology["families"].items() if k not in removed and len(v["elements"])}
        # nodes that are not mesh nodes (centrosome, MT inner nodes) exist only if a kept
        # family uses them: a node without elements would make the tangent singular
        used = np.zeros(len(coords), dtype=bool)
        for spec in families.values():
            used[np.asarray(spec["elements"], dtype=np.int64).ravel()] = True
        added = ~embedded & used
        topo_node = anchor.copy()
        topo_node[added] = n_mesh + np.arange(int(added.sum()))
        extra = coords[added]
    conn_of = {fam: topo_node[np.asarray(spec["elements"], dtype=np.int64)] for fam, spec in families.items()}
    x0 = np.vstack([points, extra])
    pins = []
    if "MT" in families and "cell" in families["MT"]:
        conn_of["MT"], x0, pins = mt_pin_joints(conn_of["MT"], np.asarray(families["MT"]["cell"], np.int64), x0)
    n_nodes = x0.shape[0]
    rot_nodes = np.zeros(0, dtype=np.int64)
    if "MT" in families:
        rot_nodes = np.unique(conn_of["MT"])
    dofmap = DofMap(n_nodes, rot_nodes)
    state0 = State.initial(x0, dofmap.n_rot)

    # --- continuum ----------------------------------------------------------------------------
    sets = []
    tets = np.asarray(mesh["tets"], dtype=np.int64)
    region = np.asarray(mesh["tet_region"])
    for part in ("cytoplasm", "nucleus"):
        rid = REGION_IDS[part]
        conn = tets[region == rid]
        sets.append(SolidElementSet(part, conn, x0, dofmap.solid_element_dofs(conn),
                                    mat[part]["shear_modulus_Pa"], mat[part]["bulk_modulus_Pa"],
                                    quadrature_degree=quadrature_degree))
    layers = [(mat["membrane"]["shear_modulus_Pa"], mat["membrane"]["thickness_um"])]
    if model == "adherent":  # paper, Section 2.3: actin cortex added to the shell elements
        layers.append((mat["cortex"]["shear_modulus_Pa"], mat["cortex"]["thickness_um"]))
    tris = np.asarray(mesh["surface_tris"], dtype=np.int64)
    sets.append(MembraneElementSet("membrane", tris, x0, dofmap.solid_element_dofs(tris), layers=layers,
                                   wrinkling=mat["membrane"]["wrinkling"]))
    element_cell = {}
    if "tet_cell" in mesh:
        element_cell = {"cytoplasm": mesh["tet_cell"][region == REGION_IDS["cytoplasm"]],
                        "nucleus": mesh["tet_cell"][region == REGION_IDS["nucleus"]],
                        "membrane": np.asarray(mesh["surface_tri_cell"])}
    tie_pairs = list(pins)
    if str(mesh.get("junction_reading", "")) == "springs":
        sets.append(junction_spring_set(mesh, dofmap, mat["junction"]))
    elif str(mesh.get("boundary", "")) == "periodic":
        tie_pairs += periodic_face_pairs(mesh)
    constraints = None
    if tie_pairs:
        from endopipe.fem.periodic import PeriodicConstraints

        constraints = PeriodicConstraints(x0, tie_pairs)

    # --- cytoskeleton -------------------------------------------------------------------------
    family_sets = {}
    for fam, spec in families.items():
        conn = conn_of[fam]
        es = filament_element_set(fam, conn, x0, dofmap, sections[fam], cfg)
        sets.append(es)
        family_sets[fam] = es
        if "cell" in spec:
            element_cell[fam] = np.asarray(spec["cell"], dtype=np.int64)
    return CellModel(model, variant, dofmap, state0, sets, mesh, topology, topo_node, family_sets,
                     {fam: sections[fam] for fam in families}, element_cell, constraints)


def periodic_face_pairs(mesh: dict) -> list:
    """The `fem.periodic.FacePair`s of the periodic cell's mesh arrays (`frame.monolayer.periodic_unit`):
    side k's nodes the slaves of their images on side k + 3, a = L_k."""
    from endopipe.fem.periodic import FacePair

    pair = np.asarray(mesh["periodic_pair"], np.int64)
    slave, master = np.asarray(mesh["periodic_slave_nodes"], np.int64), np.asarray(mesh["periodic_master_nodes"], np.int64)
    lattice = np.asarray(mesh["periodic_lattice_um"], float)
    return [FacePair(f"side {k} / side {k + 3}", slave[pair == k], master[pair == k], lattice[k]) for k in range(3)]


def mt_pin_joints(conn: np.ndarray, cell: np.ndarray, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray, list]:
    """Each cell's MTs pinned at a node they share with other cells' MTs (conn (n, 2), cell (n,)).

    In the tied monolayer the FAs of three cells at a vertex are one node; with one set of
    rotations there, their MTs would be welded together.  A cell's MT end rotates freely at its
    FA, as in the single cell (this module's docstring), so every cell but the node's first
    gets its own copy of the node, tied to it in translation only (`fem.periodic.FacePair` with
    a = 0): the periodic cell's images are tied the same way (its rotations stay free).
    Returns the new conn, x0 with the copies appended, and the ties."""
    from endopipe.fem.periodic import FacePair

    conn = conn.copy()
    ends = np.column_stack([conn.ravel(), np.repeat(cell, 2)])
    node_cells = np.unique(ends, axis=0)
    first_cell = {}
    copies = []  # (node, cell)
    for node, c in node_cells.tolist():
        if node in first_cell:
            copies.append((node, c))
        else:
            first_cell[node] = c
    if not copies:
        return conn, x0, []
    n0 = len(x0)
    copy_of = {key: n0 + k for k, key in enumerate(copies)}
    flat = conn.ravel()
    owner = np.repeat(cell, 2)
    for k, (node, c) in enumerate(zip(flat.tolist(), owner.tolist())):
        new = copy_of.get((node, c))
        if new is not None:
            flat[k] = new
    originals = np.array([node for node, _ in copies], np.int64)
    x0 = np.vstack([x0, x0[originals]])
    pins = [FacePair("MT pin joints at the nodes several cells' MTs share", n0 + np.arange(len(copies)), originals,
                     np.zeros(3))]
    return flat.reshape(conn.shape), x0, pins


def junction_spring_set(mesh: dict, dofmap: DofMap, junction_cfg: dict):
    """The monolayer's junction springs (`geometry.monolayer.junction: springs`): one per node
    pair of the shared faces, k_n and k_t = the stiffness per area (materials.junction, Pa/um)
    times the node's share of the face (um^2), so pN/um.  Across the periodic cell's seams each
    spring joins a node to its image, X_a - X_b the lattice vector."""
    from endopipe.fem.elements.spring import JunctionSpringSet

    k_n = junction_cfg["normal_stiffness_Pa_per_um"]
    if k_n is None:
        raise ValueError("materials.junction.normal_stiffness_Pa_per_um is not set, but the monolayer's junction "
                         "reading is springs: give a stiffness per area (Pa/um), or choose junction: tied")
    k_t = junction_cfg["tangential_stiffness_Pa_per_um"]
    k_t = k_n if k_t is None else k_t
    conn = np.column_stack([mesh["junction_node_a"], mesh["junction_node_b"]]).astype(np.int64)
    w = np.asarray(mesh["junction_weight_um2"], float)
    points = np.asarray(mesh["points_um"], float)
    image = points[conn[:, 0]] - points[conn[:, 1]] if str(mesh.get("boundary", "")) == "periodic" else None
    return JunctionSpringSet("junction", conn, dofmap.solid_element_dofs(conn), float(k_n) * w, float(k_t) * w,
                             np.asarray(mesh["junction_normal"], float), image)


def filament_element_set(family: str, conn: np.ndarray, x_ref_um: np.ndarray, dofmap: DofMap, section: dict,
                         cfg: dict):
    """The element set of one filament family, stress-free (but for its prestrain) at `x_ref_um`.

    MT: corotational beams (E, G, A, I, J of the tube); AF / AB / IF: tension-only trusses (EA,
    prestrain eps0, smoothed by solver.truss_slack_smoothing_strain).
    """
    from endopipe.fem.elements.beam import BeamElementSet
    from endopipe.fem.elements.truss import TrussElementSet

    if family == "MT":
        return BeamElementSet("MT", conn, x_ref_um, dofmap.beam_element_dofs(conn), dofmap.rot_index_of_node[conn],
                              section["youngs_modulus_Pa"], section["shear_modulus_Pa"], section["area_um2"],
                              section["second_moment_um4"], section["polar_moment_um4"])
    return TrussElementSet(family, conn, x_ref_um, dofmap.solid_element_dofs(conn), section["EA_pN"],
                           section["prestrain"], tension_only=True,
                           slack_smoothing_strain=cfg["solver"]["truss_slack_smoothing_strain"])
