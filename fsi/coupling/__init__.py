"""Coupling between fsi.fluid and fsi.structure: interface, transfer, staggered scheme."""
