"""Write meshes/cylindrical_panel.msh: a 90° cylindrical panel, R = 1 m, H = 1 m, 8 x 8
quadratic cells; physical edges "bottom", "top", "side0", "side1". Run from the repository
root:  python meshes/cylindrical_panel.py
"""

from pathlib import Path

import numpy as np

from fsi.structure import meshing

if __name__ == "__main__":
    out = Path(__file__).with_suffix(".msh")
    sm = meshing.write_msh(out, meshing.cylindrical_panel, 1.0, 1.0, np.pi / 2, 8, 8)
    print(
        f"wrote {out}: {sm.mesh.topology.index_map(2).size_local} cells, edges {sorted(sm.edges)}"
    )
