"""Write meshes/hemisphere.msh: the upper hemisphere R = 1 m (a tank head), quadratic
quadrilaterals about π R/16 in size; physical edge "equator". Run from the repository root:
python meshes/hemisphere.py
"""

from pathlib import Path

from fsi.structure import meshing

if __name__ == "__main__":
    out = Path(__file__).with_suffix(".msh")
    sm = meshing.write_msh(out, meshing.hemisphere, 1.0, 8)
    print(
        f"wrote {out}: {sm.mesh.topology.index_map(2).size_local} cells, edges {sorted(sm.edges)}"
    )
