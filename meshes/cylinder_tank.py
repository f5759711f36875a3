"""Write meshes/cylinder_tank.msh: the quadratic mesh of scenes/cylindrical_tank.toml.

A cylindrical tank wall R = 5 m, H = 10 m (axis z, base z = 0), 32 cells around x 60 up,
graded 40:1 towards the clamped base; physical edges "bottom" and "top". Run from the
repository root:  python meshes/cylinder_tank.py
"""

from pathlib import Path

from fsi.structure import meshing

if __name__ == "__main__":
    out = Path(__file__).with_suffix(".msh")
    sm = meshing.write_msh(out, meshing.cylinder, 5.0, 10.0, 32, 60, grading=40.0)
    print(
        f"wrote {out}: {sm.mesh.topology.index_map(2).size_local} cells, edges {sorted(sm.edges)}"
    )
