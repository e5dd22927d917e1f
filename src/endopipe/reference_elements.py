"""The reference tetrahedron and triangle: node numbering, edges and faces (VTK's order).

Reference tetrahedron: vertices 0:(0,0,0), 1:(1,0,0), 2:(0,1,0), 3:(0,0,1); tet10 adds the
mid-edge nodes 4..9 on the edges of `TET_EDGES`, in that order.  Reference triangle: vertices
0:(0,0), 1:(1,0), 2:(0,1); tri6 adds 3..5 on the edges of `TRI_EDGES`.  The meshes, the element
shape functions, the quality checks and the pictures all use these tables.
"""
from __future__ import annotations

import numpy as np

#: Edges of the tetrahedron; edge k carries tet10 node 4 + k.
TET_EDGES = np.array([(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)])
#: Faces of the tetrahedron, face k opposite vertex k, numbered outward (right-handed).
TET_FACES = np.array([(1, 2, 3), (0, 3, 2), (0, 1, 3), (0, 2, 1)])
#: Edges of the triangle; edge k carries tri6 node 3 + k.
TRI_EDGES = np.array([(0, 1), (1, 2), (2, 0)])
#: Gradient of the barycentric coordinates L0..L3 with respect to (xi, eta, zeta).
TET_DL_DXI = np.array([[-1.0, -1.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
