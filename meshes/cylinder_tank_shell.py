"""Write meshes/cylinder_tank_shell.msh: the quadratic mesh of scenes/cylindrical_tank_joined.toml.

The side wall and the flat bottom of a cylindrical tank as one folded shell (mid-surface
radius R + t/2 = 1.01 m, the bottom at z = -0.01 m, the wall up to 1.3 m): the bottom's O-grid
of 260 cells (40 around its rim) and the wall's 40 x 13 cells extruded from that rim, sharing
the nodes of the junction ring; physical edges "ring" and "top". Run from the repository
root:  python meshes/cylinder_tank_shell.py
"""

from pathlib import Path

from fsi.structure import meshing

if __name__ == "__main__":
    out = Path(__file__).with_suffix(".msh")
    n_circ, n_radial = meshing.disc_counts(256)
    sm = meshing.write_msh(out, meshing.tank_shell, 1.01, 1.3, n_circ, n_radial, 13, z=-0.01)
    print(
        f"wrote {out}: {sm.mesh.topology.index_map(2).size_local} cells, edges {sorted(sm.edges)}"
    )
