"""Meshes of the four cell models: volumes against closed forms, conformity, orientation,
node order, Jacobians, anchors, determinism, files and the CLI (coarse meshes, fast)."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

gmsh = pytest.importorskip("gmsh")

from endopipe.frame import mesh as M  # noqa: E402
from endopipe.frame import mesh_quality as mq  # noqa: E402
from endopipe.config import ConfigError, load_config, load_schema  # noqa: E402
from endopipe.frame.geometry import build_geometry, hexagon_corners_um  # noqa: E402
from endopipe.reference_elements import TET_EDGES, TET_FACES  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
MODELS = ("suspended", "adherent", "flat", "dome")
COARSE = 2.5  # the CI size factor


def _cfg(**mesh):
    overrides = {f"mesh.{k}": v for k, v in mesh.items()}
    return load_config(REPO / "config" / "config.yaml", overrides)


_CACHE = {}


def _mesh(model, factor=COARSE, order=2, anchors=None):
    key = (model, factor, order, None if anchors is None else anchors.tobytes())
    if key not in _CACHE:
        _CACHE[key] = M.build_mesh(model, _cfg(size_factor=factor, order=order), anchors)
    return _CACHE[key]


def _faces(tets):
    f = tets[:, TET_FACES].reshape(-1, 3)
    return np.sort(f, axis=1), np.repeat(np.arange(len(tets)), 4)


def _rows(a):
    return {tuple(r) for r in np.sort(a, axis=1).tolist()}


# ------------------------------------------------------------------ elementary checks
def test_gamma_and_volume_on_reference_elements():
    p = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)  # regular tetrahedron
    tet = np.array([[0, 1, 2, 3]])
    if mq.straight_volumes_um3(p, tet)[0] < 0:
        tet = tet[:, [0, 2, 1, 3]]
    assert mq.tet_gamma(p, tet)[0] == pytest.approx(1.0, abs=1e-12)
    # edge length 2 sqrt 2: V = a^3 / (6 sqrt 2) = 8/3
    assert mq.straight_volumes_um3(p, tet)[0] == pytest.approx(8.0 / 3.0, rel=1e-12)
    # the collapsed Gauss rule integrates x^a y^b z^c over the unit tetrahedron exactly
    # (degree <= 3): int = a! b! c! / (a + b + c + 3)!
    xi, w = mq.tet_quadrature(3)
    assert w.sum() == pytest.approx(1.0 / 6.0, rel=1e-14)
    assert np.sum(w * xi[:, 0] ** 2 * xi[:, 1]) == pytest.approx(2.0 / 720.0, rel=1e-12)
    # a straight tet10 (mid nodes at the midpoints) has the volume of its vertices
    verts = p[tet[0]]
    p10 = np.vstack([verts, 0.5 * (verts[TET_EDGES[:, 0]] + verts[TET_EDGES[:, 1]])])
    assert mq.tet_volumes_um3(p10, np.arange(10)[None])[0] == pytest.approx(8.0 / 3.0, rel=1e-12)


def test_gmsh_library_check(monkeypatch):
    assert M.check_gmsh_library() == gmsh.__version__
    monkeypatch.setattr(gmsh, "__version__", "0.0.1")
    with pytest.raises(M.MeshError, match="library"):
        M.check_gmsh_library()


def test_bad_config_is_named():
    cfg = _cfg()
    cfg["mesh"]["order"] = 3
    with pytest.raises(ValueError, match=r"mesh\.order: 3 -- must be one of 1, 2"):
        M.build_mesh("suspended", cfg, None)
    cfg = _cfg()
    cfg["mesh"]["slab"]["z_stretch"] = 0
    with pytest.raises(ConfigError, match=r"mesh\.slab\.z_stretch: 0 -- must be >= 1"):
        M.build_mesh("flat", cfg, None)


def test_mesh_defaults_come_from_the_schema():
    """The schema is the only source of the mesh defaults: a missing key or section is filled
    with them, a loaded config's section comes back unchanged."""
    schema = load_schema()["properties"]["mesh"]["properties"]
    cfg = _cfg()
    assert M.mesh_params(cfg) == cfg["mesh"]
    filled = M.mesh_params({})
    assert filled["order"] == schema["order"]["default"] and filled["size_factor"] == schema["size_factor"]["default"]
    assert filled["slab"] == {k: p["default"] for k, p in schema["slab"]["properties"].items()}
    del cfg["mesh"]["slab"], cfg["mesh"]["size_factor"]
    assert M.mesh_sizes("flat", M.mesh_params(cfg)) == M.mesh_sizes("flat", M.mesh_params({}))


# ------------------------------------------------------------------ volumes
def _p2_volume_tol(h_um, r_um):
    """Bound on the relative volume error of a P2 surface of edge h on radius of curvature R.

    Quadratic interpolation of an arc through equally spaced nodes (spacing d = h / (2R) in
    angle) errs by at most R d^3 / (9 sqrt 3); a volume error is 3 times the relative radial
    error.  Gmsh's mid nodes are at parametric midpoints, not at equal arc length: factor 2.
    """
    return 2.0 * 3.0 * (h_um / (2.0 * r_um)) ** 3 / (9.0 * np.sqrt(3.0))


def _max_edge(points, tris):
    p = points[tris[:, :3]]
    return max(np.linalg.norm(p[:, i] - p[:, (i + 1) % 3], axis=1).max() for i in range(3))


@pytest.mark.parametrize("model", MODELS)
def test_volumes_against_closed_forms(model):
    cfg = _cfg(size_factor=COARSE)
    m = _mesh(model)
    q = M.mesh_quality(m, cfg)
    g = cfg["geometry"]
    v_cell = q["volume"]["cytoplasm_mesh_um3"] + q["volume"]["nucleus_mesh_um3"]
    v_nuc = q["volume"]["nucleus_mesh_um3"]
    p = m.points_um.copy()
    if model == "suspended":
        r_cell, r_nuc = g["suspended"]["cell_diameter_um"] / 2, g["suspended"]["nucleus_diameter_um"] / 2
        exact_cell, exact_nuc = 4 / 3 * np.pi * r_cell**3, 4 / 3 * np.pi * r_nuc**3
        tol_cell = _p2_volume_tol(_max_edge(p, m.surface_tris), r_cell)
    elif model == "adherent":
        ga = g["adherent"]
        a, h = ga["base_diameter_um"] / 2, ga["height_um"]
        big_r = (a * a + h * h) / (2 * h)
        exact_cell = np.pi * h * h * (3 * big_r - h) / 3  # spherical cap
        an, cn = ga["nucleus_horizontal_axis_um"] / 2, ga["nucleus_height_um"] / 2
        exact_nuc = 4 / 3 * np.pi * an * an * cn
        r_nuc = cn * cn / an  # smallest radius of curvature of the spheroid (equator, meridian)
        tol_cell = _p2_volume_tol(_max_edge(p, m.surface_tris), big_r)
    else:
        gf = g["flat"]
        s = cfg["mesh"]["slab"]["z_stretch"]
        exact_cell = 1.5 * np.sqrt(3) * gf["edge_um"] ** 2 * gf["thickness_um"]  # hexagonal prism
        an, cn = gf["nucleus_horizontal_axis_um"] / 2, gf["nucleus_height_um"] / 2
        exact_nuc = 4 / 3 * np.pi * an * an * cn
        # the error is affine invariant: judge it in the stretched space where it was meshed
        cn = cn * s
        r_nuc = cn * cn / an
        if model == "dome":
            p = M.dome_map(build_geometry("dome", g), p, inverse=True)
        p[:, 2] *= s
        tol_cell = 1e-12  # planar faces: exact
        if model == "dome":
            d = g["dome"]
            big_r, t, delta = d["dome_radius_um"], gf["thickness_um"], d["height_increase"]
            exact_cell += 2 * np.pi * t * delta * big_r**2 * (0.25 - 1 / np.pi**2)
            # top z = t (1 + delta cos^2(pi r / 2R)): P2 interpolation error <= |H'''| h^3 / (72 sqrt 3)
            # with |H'''| <= t delta (pi / R)^3 / 2 and h the in-plane edge, relative to the mean height t
            h_top = _max_edge(m.points_um * [1, 1, 0], m.surface_tris[m.surface_tri_face == 1])
            tol_cell = t * delta * (np.pi / big_r) ** 3 / 2 * h_top**3 / (72 * np.sqrt(3)) / t
    tol_nuc = _p2_volume_tol(_max_edge(p, m.nucleus_surface_tris), r_nuc)
    assert abs(v_nuc / exact_nuc - 1) < tol_nuc
    assert abs(v_cell / exact_cell - 1) < tol_cell + 1e-12
    # geometry.py agrees with the closed forms written here
    geo = build_geometry(model, g)
    assert geo.cell_volume_um3 == pytest.approx(exact_cell, rel=1e-12)
    assert geo.nucleus_volume_um3 == pytest.approx(exact_nuc, rel=1e-12)


# ------------------------------------------------------------------ topology of the mesh
@pytest.mark.parametrize("model", MODELS)
def test_conforming_interface_and_boundary(model):
    m = _mesh(model, order=1)
    p, tets = m.points_um, m.tets
    # no duplicate nodes, no orphans
    assert len(np.unique(np.round(p, 9), axis=0)) == len(p)
    assert np.array_equal(np.unique(tets), np.arange(len(p)))
    faces, owner = _faces(tets)
    key = [tuple(f) for f in faces.tolist()]
    by_face = {}
    for k, o in zip(key, owner):
        by_face.setdefault(k, []).append(o)
    # each nucleus-surface triangle: one cytoplasm and one nucleus tetrahedron
    for tri in np.sort(m.nucleus_surface_tris[:, :3], axis=1).tolist():
        regions = sorted(m.tet_region[by_face[tuple(tri)]].tolist())
        assert regions == [1, 2]
    # the faces met once are exactly the outer surface triangles
    once = {k for k, v in by_face.items() if len(v) == 1}
    assert once == _rows(m.surface_tris[:, :3])
    # the region-changing faces are exactly the nucleus surface
    two = {k for k, v in by_face.items() if len(v) == 2 and m.tet_region[v[0]] != m.tet_region[v[1]]}
    assert two == _rows(m.nucleus_surface_tris[:, :3])
    assert set(np.unique(m.surface_tri_face).tolist()) == set(M.FACE_IDS[model].values())


@pytest.mark.parametrize("model", MODELS)
def test_outward_orientation(model):
    m = _mesh(model)
    p = m.points_um
    tri = p[m.surface_tris[:, :3]]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    # divergence theorem on the straight triangles: sum det[p0, p1, p2] / 6 = enclosed volume
    enclosed = np.einsum("ci,ci->c", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0
    assert enclosed == pytest.approx(mq.straight_volumes_um3(p, m.tets).sum(), rel=1e-10)
    # and each normal points away from the tetrahedron it bounds
    _, tet = M._orient_triangles(p, m.tets, m.surface_tris)
    away = np.einsum("ci,ci->c", normal, tri.mean(axis=1) - p[m.tets[tet, :4]].mean(axis=1))
    assert np.all(away > 0)
    # nucleus triangles point out of the nucleus: enclosed volume = nucleus (straight) volume
    nt = p[m.nucleus_surface_tris[:, :3]]
    v = np.einsum("ci,ci->c", nt[:, 0], np.cross(nt[:, 1], nt[:, 2])).sum() / 6.0
    assert v == pytest.approx(mq.straight_volumes_um3(p, m.tets[m.tet_region == 2]).sum(), rel=1e-10)


@pytest.mark.parametrize("model", ["suspended", "adherent", "flat"])
def test_tet10_vtk_node_order(model):
    m = _mesh(model)
    assert m.tets.shape[1] == 10 and m.surface_tris.shape[1] == 6
    p = m.points_um
    boundary = np.zeros(len(p), bool)
    boundary[m.surface_tris.ravel()] = True
    boundary[m.nucleus_surface_tris.ravel()] = True
    t = m.tets
    # an edge with an end off the curved surfaces is straight: its mid node is the midpoint
    # VTK: 4:(0,1) 5:(1,2) 6:(0,2) 7:(0,3) 8:(1,3) 9:(2,3)
    for k, (i, j) in enumerate([(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)]):
        straight = ~(boundary[t[:, i]] & boundary[t[:, j]])
        assert straight.sum() > len(t) // 4
        e = t[straight]
        assert np.allclose(p[e[:, 4 + k]], 0.5 * (p[e[:, i]] + p[e[:, j]]), atol=1e-12)
    # triangle6: 3:(0,1) 4:(1,2) 5:(2,0); boundary mid nodes lie near (not on) the chord midpoints
    s = m.surface_tris
    for k, (i, j) in enumerate([(0, 1), (1, 2), (2, 0)]):
        chord = np.linalg.norm(p[s[:, j]] - p[s[:, i]], axis=1)
        off = np.linalg.norm(p[s[:, 3 + k]] - 0.5 * (p[s[:, i]] + p[s[:, j]]), axis=1)
        assert np.all(off < 0.25 * chord)


@pytest.mark.parametrize("factor", [COARSE, 1.0])
@pytest.mark.parametrize("model", MODELS)
def test_positive_jacobians(model, factor):
    m = _mesh(model, factor=factor)
    det, _ = mq.jacobian_determinants(m.points_um, m.tets)
    assert det.min() > 0
    assert mq.straight_volumes_um3(m.points_um, m.tets).min() > 0


def test_slab_gaps_resolved_and_dome_map():
    for factor, need in ((1.0, 2), (COARSE, 1)):
        cfg = _cfg(size_factor=factor)
        m = _mesh("flat", factor=factor)
        gap = M.gap_resolution(m, build_geometry("flat", cfg["geometry"]))
        assert min(gap.values()) >= need
    cfg = _cfg(size_factor=COARSE)
    flat, dome = _mesh("flat"), _mesh("dome")
    geo = build_geometry("dome", cfg["geometry"])
    assert np.array_equal(flat.tets, dome.tets)
    # nucleus nodes and everything below it unchanged; the top face on z = H(r)
    nuc = np.unique(dome.tets[dome.tet_region == 2])
    assert np.array_equal(dome.points_um[nuc], flat.points_um[nuc])
    top = np.unique(dome.surface_tris[dome.surface_tri_face == 1])
    r = np.hypot(*dome.points_um[top, :2].T)
    assert np.allclose(dome.points_um[top, 2], geo.top_height_um(r), atol=1e-12)
    below = flat.points_um[:, 2] <= geo.nucleus.center_um[2]
    assert np.array_equal(dome.points_um[below], flat.points_um[below])


def test_deterministic():
    cfg = _cfg(size_factor=3.0, order=1)
    for model in ("suspended", "flat"):
        a, b = M.build_mesh(model, cfg, None), M.build_mesh(model, cfg, None)
        for name, x in a.npz_arrays().items():
            assert np.array_equal(x, b.npz_arrays()[name]), name


# ------------------------------------------------------------------ anchors
def _sphere_points(r, n_lon=6, lats=(-40.0, 0.0, 40.0)):
    lon = np.deg2rad(60.0 * np.arange(n_lon))  # includes longitude 0, the OCC seam
    out = [[0, 0, r], [0, 0, -r]]
    for la in np.deg2rad(lats):
        out += [[r * np.cos(la) * np.cos(t), r * np.cos(la) * np.sin(t), r * np.sin(la)] for t in lon]
    return np.array(out, float)


def _anchor_sets():
    cfg = _cfg()
    g = cfg["geometry"]
    sus = np.vstack([_sphere_points(3.7), 0.5 * _sphere_points(3.0, lats=(-20.0, 25.0))])
    ga = build_geometry("adherent", g)
    base = np.array([[3.0, 1.0, 0.0], [-5.0, 2.0, 0.0], [10.0, 0.0, 0.0]])  # last: on the rim circle
    zc, rs = ga.params["sphere_center_z_um"], ga.params["sphere_radius_um"]
    cap = np.array([[0, 0, ga.height_um], [rs * np.sin(0.5), 0, zc + rs * np.cos(0.5)]])
    nuc = ga.nucleus.from_unit_sphere(_sphere_points(1.0, n_lon=4, lats=(30.0,)))
    adh = np.vstack([base, cap, nuc])
    gf = build_geometry("flat", g)
    corners = hexagon_corners_um(g["flat"]["edge_um"])
    prism = np.vstack([np.column_stack([corners, np.zeros(6)]), np.column_stack([corners, np.full(6, 0.5)])])
    fnuc = gf.nucleus.from_unit_sphere(_sphere_points(1.0, n_lon=6, lats=(-50.0, 50.0))[2:])
    side = 0.5 * (corners[0] + corners[1])
    extra = np.array([[2.0, 3.0, 0.5], [5.0, -4.0, 0.0], [side[0], side[1], 0.25]])  # top, bottom, side
    flat = np.vstack([prism, fnuc, extra])
    gd = build_geometry("dome", g)
    dtop = np.array([[1.0, 2.0, float(gd.top_height_um(np.hypot(1.0, 2.0)))]])
    dome = np.vstack([prism, fnuc, dtop])
    return {"suspended": sus, "adherent": adh, "flat": flat, "dome": dome}


@pytest.mark.parametrize("model", MODELS)
def test_anchors_are_exact_mesh_vertices(model):
    pts = _anchor_sets()[model]
    m = _mesh(model, anchors=pts)
    assert m.anchor_nodes.shape == (len(pts),)
    assert np.abs(m.points_um[m.anchor_nodes] - pts).max() <= 1e-9
    assert np.isin(m.anchor_nodes, m.tets[:, :4]).all()  # vertices, not mid-edge nodes
    det, _ = mq.jacobian_determinants(m.points_um, m.tets)
    assert det.min() > 0


def test_anchor_off_surface_is_an_error():
    with pytest.raises(ValueError, match="neither the cell surface nor the nucleus"):
        M.build_mesh("suspended", _cfg(size_factor=3.0, order=1), np.array([[0.0, 0.0, 2.5]]))


# ------------------------------------------------------------------ files and CLI
def _topology_json(path, model):
    pts = _anchor_sets()[model][:4]
    coords = [[0.1, 0.2, 0.3]] + pts.tolist() + [[0.3, 0.2, 0.1]]
    kinds = ["centrosome", "fa", "fa", "nucleus_anchor", "fa", "mt_inner"]
    path.write_text(json.dumps({"model": model, "nodes": {"coordinates_um": coords, "kind": kinds}}))
    return np.array(coords), kinds


def test_write_mesh_files(tmp_path):
    import meshio

    topo = tmp_path / "topo.json"
    coords, kinds = _topology_json(topo, "suspended")
    cfg = _cfg(size_factor=3.0)
    q = M.write_mesh("suspended", cfg, topo, tmp_path / "m.vtu", tmp_path / "m.npz", tmp_path / "q.json")
    z = np.load(tmp_path / "m.npz")
    an = z["anchor_nodes"]
    assert an.tolist()[0] == -1 and an.tolist()[-1] == -1 and np.all(an[1:5] >= 0)
    assert np.abs(z["points_um"][an[1:5]] - coords[1:5]).max() <= 1e-9
    assert z["tets"].dtype == np.int64 and z["tet_region"].dtype == np.int32
    assert json.loads(str(z["face_names"])) == {"1": "outer"}
    v = meshio.read(tmp_path / "m.vtu")
    assert [c.type for c in v.cells] == ["tetra10", "triangle6"]
    assert set(v.cell_data["region"][1].tolist()) == {3}
    assert json.loads((tmp_path / "q.json").read_text())["counts"]["tets"] == q["counts"]["tets"] == len(z["tets"])
    assert not list(tmp_path.glob("*.tmp")) and not list(tmp_path.glob("*.part"))


def test_cli_mesh_smoke(tmp_path):
    import endopipe.cli  # noqa: F401
    topo = tmp_path / "topo.json"
    _topology_json(topo, "flat")
    out = subprocess.run(
        [sys.executable, "-m", "endopipe.cli", "mesh", "--config", str(REPO / "config" / "ci.yaml"),
         "--set", "mesh.order=1", "--model", "flat", "--topology", str(topo),
         "--out-vtu", str(tmp_path / "f.vtu"), "--out-npz", str(tmp_path / "f.npz"),
         "--out-quality", str(tmp_path / "f.json")],
        capture_output=True, text=True, cwd=REPO,
        env={**__import__("os").environ, "PYTHONPATH": str(REPO / "src")},
    )
    assert out.returncode == 0, out.stderr
    q = json.loads((tmp_path / "f.json").read_text())
    assert q["model"] == "flat" and q["order"] == 1 and q["gap"]["tets_above_nucleus_centre"] >= 1


def test_a_gmsh_that_cannot_load_its_library_names_the_packages(monkeypatch):
    """A slim image: the wheel's libgmsh misses its X11/GL libraries and `import gmsh` raises
    OSError; the mesh job says which system packages to install instead of a bare OSError."""
    import builtins

    from endopipe.frame.mesh import GMSH_SYSTEM_PACKAGES, MeshError, check_gmsh_library

    real_import = builtins.__import__

    def no_libgl(name, *args, **kwargs):
        if name == "gmsh":
            raise OSError("libGLU.so.1: cannot open shared object file: No such file or directory")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_libgl)
    with pytest.raises(MeshError) as err:
        check_gmsh_library()
    assert "libGLU.so.1" in str(err.value) and "apt-get install " + " ".join(GMSH_SYSTEM_PACKAGES) in str(err.value)
