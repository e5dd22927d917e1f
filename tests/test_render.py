"""Report pictures from state VTU files (endopipe.results.pictures), on a tiny hand-made VTU.

The tiny cell: the box [0, 2] x [0, 1] x [0, 1] um made of two unit cubes, each split into six
tetrahedra along its main diagonal (Kuhn), quadratic (tetra10) like the real meshes.  The cube
x < 1 is cytoplasm (region 1), the cube x > 1 the nucleus (region 2); the box surface is the
membrane (triangle6, region 3); three lines are AF, IF and MT.  Written with meshio in the layout
of endopipe.job.vtu.write_state_vtu (one block per set, every field on every block, NaN where a
field does not apply).
"""
import itertools

import numpy as np
import pytest

from endopipe.reference_elements import TET_EDGES, TET_FACES, TRI_EDGES
from endopipe.results.pictures.geometry import (SLAB_EXAGGERATION, boundary_faces, linear_subtets, section_polygons,
                                                surface_triangles, z_exaggeration)
from endopipe.results.pictures.nucleus import render_nucleus_strain
from endopipe.results.pictures.overview import render_model_overview
from endopipe.results.pictures.run_figures import render_run_figures
from endopipe.results.pictures.section import render_cytoplasm_shear
from endopipe.results.pictures.state_vtu import read_vtu, run_labels

CELL_FIELDS = ("eps1_log_max", "eps3_log_min", "J", "shear_strain_xz_abs_max", "force_pN", "strain", "slack",
               "bending_moment_max_pN_um")
NUCLEUS_EPS1 = np.array([0.011, 0.025, 0.032, 0.047, 0.052, 0.064])  # one per nucleus tet
CYTO_EPS1 = np.full(6, 0.5)  # larger than every nucleus value: a range over the wrong set shows
CYTO_SHEAR = np.array([0.10, 0.20, 0.30, 0.15, 0.25, 0.35])


def kuhn_cube(origin):
    """Corner coordinates (6, 4, 3) of the six Kuhn tetrahedra of the unit cube at `origin`."""
    tets = []
    for perm in itertools.permutations(range(3)):
        v = [np.zeros(3)]
        for axis in perm:
            v.append(v[-1] + np.eye(3)[axis])
        tets.append(np.asarray(v) + origin)
    return np.asarray(tets)


def tiny_mesh():
    """points (n, 3), tetra10 of cytoplasm and nucleus, triangle6 membrane, lines."""
    points, index = [], {}

    def node(x):
        key = tuple(np.round(np.asarray(x, float), 9))
        if key not in index:
            index[key] = len(points)
            points.append(key)
        return index[key]

    blocks = []
    for origin in ((0, 0, 0), (1, 0, 0)):
        conn = []
        for corners in kuhn_cube(np.asarray(origin, float)):
            if np.linalg.det(corners[1:] - corners[0]) < 0:  # positively oriented, like gmsh's
                corners = corners[[0, 2, 1, 3]]
            ids = [node(c) for c in corners] + [node(0.5 * (corners[a] + corners[b])) for a, b in TET_EDGES]
            conn.append(ids)
        blocks.append(np.asarray(conn))
    x = np.asarray(points)
    # membrane: the faces on the box surface, as triangle6 (corner, corner, corner, mids 01, 12, 20)
    tri6 = []
    for conn in blocks:
        for tet in conn:
            for face in TET_FACES:
                c = x[tet[face]]
                on_box = any(np.allclose(c[:, k], v) for k, v in ((0, 0), (0, 2), (1, 0), (1, 1), (2, 0), (2, 1)))
                if on_box:
                    ids = [tet[i] for i in face]
                    mids = [node(0.5 * (x[ids[a]] + x[ids[b]])) for a, b in TRI_EDGES]
                    tri6.append(ids + mids)
    lines = {4: [[node((0, 0, 0)), node((2, 1, 1))]], 6: [[node((1, 0.5, 0.5)), node((0, 1, 0))]],
             7: [[node((0.5, 0.5, 0.5)), node((1.5, 0.5, 0.5))]]}
    return x, blocks[0], blocks[1], np.asarray(tri6), lines


def write_tiny_vtu(path, drop_field=None):
    """Write the tiny cell to `path` (displacement: a simple shear u_x = 0.2 z plus a small squeeze)."""
    import meshio

    x, cyto, nuc, tri6, lines = tiny_mesh()
    u = np.column_stack([0.2 * x[:, 2], np.zeros(len(x)), -0.05 * x[:, 2]])
    nan = lambda n: np.full(n, np.nan)  # noqa: E731
    sets = [
        ("tetra10", cyto, 1, {"eps1_log_max": CYTO_EPS1, "eps3_log_min": -CYTO_EPS1, "J": np.ones(6),
                              "shear_strain_xz_abs_max": CYTO_SHEAR}),
        ("tetra10", nuc, 2, {"eps1_log_max": NUCLEUS_EPS1, "eps3_log_min": -NUCLEUS_EPS1[::-1], "J": np.ones(6),
                             "shear_strain_xz_abs_max": np.full(6, 0.9)}),
        ("triangle6", tri6, 3, {}),
    ] + [("line", np.asarray(c), r, {"force_pN": np.array([10.0 * r]), "strain": np.array([0.01]),
                                     "slack": np.array([0.0]), "bending_moment_max_pN_um": nan(1)})
         for r, c in lines.items()]
    cells, cell_data = [], {"region": []}
    fields = [f for f in CELL_FIELDS if f != drop_field]
    for f in fields:
        cell_data[f] = []
    for ctype, conn, region, data in sets:
        n = len(conn)
        cells.append((ctype, np.asarray(conn, np.int64)))
        cell_data["region"].append(np.full(n, region, dtype=np.int32))
        for f in fields:
            cell_data[f].append(np.asarray(data.get(f, nan(n)), float))
    meshio.write(path, meshio.Mesh(x, cells, point_data={"displacement_um": u}, cell_data=cell_data),
                 file_format="vtu")
    return path


@pytest.fixture
def tiny_vtu(tmp_path):
    return write_tiny_vtu(tmp_path / "final.vtu")


def png_size(path):
    from matplotlib.image import imread

    h, w = imread(path).shape[:2]
    return w, h


def expected_nucleus_faces(x, nuc):
    """Faces of the nucleus cube's Kuhn tets that lie on the cube's surface, found geometrically."""
    faces = set()
    for tet in nuc[:, :4]:
        for trio in itertools.combinations(tet, 3):
            c = x[list(trio)]
            if any(np.allclose(c[:, k], v) for k, v in ((0, 1), (0, 2), (1, 0), (1, 1), (2, 0), (2, 1))):
                faces.add(tuple(sorted(trio)))
    return faces


def test_reader_sees_the_layout(tiny_vtu):
    cells = read_vtu(tiny_vtu)
    conn, fields = cells.tets(2)
    assert conn.shape == (6, 10)
    np.testing.assert_array_equal(fields["eps1_log_max"], NUCLEUS_EPS1)
    _t, lines, lf = cells.cells([4, 5, 6, 7], ("line",))
    assert sorted(lf["region"].tolist()) == [4, 6, 7]


def test_nucleus_boundary_faces_are_the_cube_surface(tiny_vtu):
    cells = read_vtu(tiny_vtu)
    nuc, _f = cells.tets(2)
    x = cells.x0
    faces, owner, local = boundary_faces(nuc, x)
    expected = expected_nucleus_faces(x, nuc)
    assert len(expected) == 12  # 6 squares x 2 triangles, the interface with the cytoplasm included
    got = [tuple(sorted(f)) for f in faces.tolist()]
    assert len(got) == len(set(got))
    assert set(got) == expected
    # the same from the corner nodes only (linear tets)
    faces4, _o, _l = boundary_faces(nuc[:, :4], x)
    assert {tuple(sorted(f)) for f in faces4.tolist()} == expected
    # local indices point at the same nodes, and every face normal points out of the cube
    np.testing.assert_array_equal(np.take_along_axis(nuc[owner], local, axis=1), faces)
    a, b, c = x[faces[:, 0]], x[faces[:, 1]], x[faces[:, 2]]
    normal = np.cross(b - a, c - a)
    assert np.all(np.einsum("ij,ij->i", normal, (a + b + c) / 3 - [1.5, 0.5, 0.5]) > 0)


def test_whole_box_boundary_excludes_the_interface():
    x, cyto, nuc, _tri6, _lines = tiny_mesh()
    faces, _o, _l = boundary_faces(np.concatenate([cyto, nuc]), x)
    assert len(faces) == 20  # 10 unit squares on the box surface; the shared face x = 1 is inside
    assert not any(np.allclose(x[f, 0], 1.0) for f in faces)


def test_surface_triangles_cover_the_nucleus_surface(tiny_vtu):
    cells = read_vtu(tiny_vtu)
    nuc, _f = cells.tets(2)
    tris, owner = surface_triangles(nuc, cells.x0)
    assert tris.shape == (48, 3)  # 12 faces x 4 sub-triangles through the mid-side nodes
    v = cells.x0[tris]
    area = 0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1)
    assert area.sum() == pytest.approx(6.0)
    assert set(owner.tolist()) <= set(range(6))


def test_section_of_the_box_has_its_area(tiny_vtu):
    cells = read_vtu(tiny_vtu)
    conn, _f = cells.tets([1, 2])
    sub, src = linear_subtets(conn)
    assert sub.shape == (96, 4)
    polys, rows = section_polygons(sub, cells.x0, cells.x0, axis=1, position=0.5 + 1e-9)
    xz = polys[:, :, [0, 2]]
    e1, e2 = xz[:, 1] - xz[:, 0], xz[:, 2] - xz[:, 0]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    assert area.sum() == pytest.approx(2.0)  # the box's x-z cross-section, 2 x 1 um
    assert np.allclose(polys[:, :, 1], 0.5)


def test_nucleus_png_size_and_colour_limits(tiny_vtu, tmp_path):
    out = tmp_path / "pics" / "nucleus.png"
    lims = render_nucleus_strain(tiny_vtu, "eps1_log_max", out)
    assert out.is_file() and png_size(out) == (900, 420)
    assert lims == (pytest.approx(NUCLEUS_EPS1.min()), pytest.approx(NUCLEUS_EPS1.max()))
    lims3 = render_nucleus_strain(tiny_vtu, "eps3_log_min", tmp_path / "n3.png", deformed=False)
    assert lims3 == (pytest.approx(-NUCLEUS_EPS1.max()), pytest.approx(-NUCLEUS_EPS1.min()))
    assert render_nucleus_strain(tiny_vtu, "eps1_log_max", tmp_path / "n.png", clim=(0, 0.1)) == (0.0, 0.1)


def test_missing_field_is_named(tmp_path):
    vtu = write_tiny_vtu(tmp_path / "final.vtu", drop_field="eps3_log_min")
    with pytest.raises(ValueError, match="eps3_log_min"):
        render_nucleus_strain(vtu, "eps3_log_min", tmp_path / "x.png")
    with pytest.raises(ValueError, match="eps9_log_mid"):
        render_nucleus_strain(vtu, "eps9_log_mid", tmp_path / "x.png")
    with pytest.raises(ValueError, match="shear_strain_xz_abs_max"):
        render_cytoplasm_shear(write_tiny_vtu(tmp_path / "b.vtu", drop_field="shear_strain_xz_abs_max"),
                                      tmp_path / "y.png")
    assert not (tmp_path / "x.png").exists()


def test_cytoplasm_shear_section(tiny_vtu, tmp_path):
    out = tmp_path / "shear.png"
    lims = render_cytoplasm_shear(tiny_vtu, out)
    assert lims == (pytest.approx(CYTO_SHEAR.min()), pytest.approx(CYTO_SHEAR.max()))
    w, h = png_size(out)
    assert w == 900 and 260 <= h <= 420
    with pytest.raises(ValueError, match="plane_axis"):
        render_cytoplasm_shear(tiny_vtu, out, plane_axis="z")
    render_cytoplasm_shear(tiny_vtu, tmp_path / "shear_x.png", plane_axis="x")


def test_overview_png(tiny_vtu, tmp_path):
    out = render_model_overview(tiny_vtu, tmp_path / "overview.png")
    assert png_size(out) == (900, 420)


def test_run_figures_names_and_determinism(tmp_path):
    import matplotlib.pyplot as plt

    open_before = plt.get_fignums()
    run = tmp_path / "runs" / "flat" / "shear" / "hybrid"
    run.mkdir(parents=True)
    write_tiny_vtu(run / "final.vtu")
    paths = render_run_figures(run, tmp_path / "out", "shear")
    assert [p.name for p in paths] == ["flat_shear_hybrid_nucleus_eps1.png", "flat_shear_hybrid_nucleus_eps3.png",
                                       "flat_shear_hybrid_cytoplasm_shear.png"]
    assert all(p.is_file() for p in paths)
    first = [p.read_bytes() for p in paths]
    again = render_run_figures(run, tmp_path / "out", "shear")
    assert [p.read_bytes() for p in again] == first  # same input, same bytes
    assert len(render_run_figures(run, tmp_path / "out2", "compression")) == 2
    assert plt.get_fignums() == open_before  # no pyplot figures left behind


def test_run_labels_and_exaggeration(tmp_path):
    assert run_labels(tmp_path / "runs" / "dome" / "shear" / "hybrid" / "final.vtu") == {
        "model": "dome", "case": "shear", "variant": "hybrid", "state": "final"}
    assert run_labels(tmp_path / "some.vtu")["model"] is None
    slab = np.array([[-12.5, -10.8, 0.0], [12.5, 10.8, 0.5]])
    sphere = np.array([[-3.7, -3.7, -3.7], [3.7, 3.7, 3.7]])
    assert z_exaggeration(slab) == SLAB_EXAGGERATION > 1
    assert z_exaggeration(sphere) == 1.0
