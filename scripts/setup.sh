#!/usr/bin/env bash
# Install what is missing, and nothing else: Debian's FEM stack for /usr/bin/python3, a venv
# that sees it (.venv, --system-site-packages), and fsi with its PyPI extras, editable.
# Idempotent: when everything is there it checks and returns in a few seconds.
set -euo pipefail
cd "$(dirname "$0")/.."

SYS_PY=/usr/bin/python3
DEBS=(python3-dolfinx-real python3-dolfinx python3-petsc4py python3-slepc4py python3-gmsh
      python3-meshio python3-numba python3-scipy python3-matplotlib python3-venv python3-pip)

if ! "$SYS_PY" -c "import dolfinx, petsc4py, slepc4py, gmsh, meshio, numba, scipy, matplotlib, ensurepip" 2>/dev/null; then
    echo "setup: installing Debian's FEM stack (${DEBS[*]})"
    SUDO=""
    if [ "$(id -u)" != 0 ]; then
        command -v sudo >/dev/null || { echo "setup: need root (or sudo) to apt-get install ${DEBS[*]}" >&2; exit 1; }
        SUDO=sudo
    fi
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${DEBS[@]}" >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
    echo "setup: creating .venv (system site packages visible)"
    "$SYS_PY" -m venv --system-site-packages .venv
fi

# pip must never replace the builds DOLFINx is made against: constrain them to what is installed.
stamp=.venv/.fsi-setup
want="$(sha256sum pyproject.toml | cut -c1-16)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ] || ! .venv/bin/python -c "import fsi, tqdm, pytest, xdist, ruff, pyvista, distributed, dask_jobqueue" 2>/dev/null; then
    echo "setup: installing fsi and its PyPI extras into .venv"
    "$SYS_PY" - > .venv/constraints.txt <<'PY'
import importlib.metadata as md
for name in ("numpy", "numba", "llvmlite", "scipy", "matplotlib", "meshio", "mpi4py", "petsc4py",
             "slepc4py", "fenics-dolfinx", "fenics-ufl", "fenics-basix", "fenics-ffcx", "cffi"):
    try:
        print(f"{name}=={md.version(name)}")
    except md.PackageNotFoundError:
        pass
PY
    PIP_CONSTRAINT=.venv/constraints.txt .venv/bin/pip install -q --disable-pip-version-check -e ".[dev]"
    echo "$want" > "$stamp"
fi
