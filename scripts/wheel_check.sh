#!/usr/bin/env bash
# The packaging stage of scripts/test.sh: builds the wheel from a clean copy of the checkout
# (the files git tracks or would add), installs it into a fresh venv made with
# --system-site-packages (Debian's numpy), and runs the Python test suite against the installed
# package from outside the source tree, with no PYTHONPATH to a build. Fails when the wheel
# lacks the extension, the type information or the maps. README.md, "Install".
#
# The copy sits at the same depth as build/release, so with ccache and CCACHE_BASEDIR at the
# checkout its objects come from the release build's; the copy is deleted before the tests, so
# nothing can be found through the source paths compiled into the extension.
set -euo pipefail
cd "$(dirname "$0")/.."
repo="$(pwd)"
python="${PYTHON:-/usr/bin/python3}"

work="${repo}/build/wheel-check"
rm -rf "${work}"
mkdir -p "${work}/src"
git ls-files -z --cached --others --exclude-standard \
  | tar --null --files-from=- --ignore-failed-read -cf - \
  | tar -xf - -C "${work}/src"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-${repo}}"
echo "wheel: building from a clean copy in ${work}/src"
(cd "${work}/src" && "${python}" -m build --wheel --no-isolation --outdir "${work}/dist" . \
  > "${work}/build.log" 2>&1) || { tail -n 40 "${work}/build.log"; exit 1; }
rm -rf "${work}/src"

wheels=("${work}"/dist/shoal-*.whl)
if [ ${#wheels[@]} -ne 1 ] || [ ! -f "${wheels[0]}" ]; then
  echo "wheel: expected one shoal-*.whl in ${work}/dist, found: ${wheels[*]}" >&2
  exit 1
fi
wheel="${wheels[0]}"
# What an installed package cannot do without.
"${python}" - "${wheel}" <<'PY'
import sys, zipfile
names = set(zipfile.ZipFile(sys.argv[1]).namelist())
need = ["shoal/__init__.py", "shoal/vector.py", "shoal/data.py", "shoal/py.typed",
        "shoal/_shoal.pyi", "shoal/maps/fish_maze.txt", "shoal/maps/monster_kong/target.csv"]
missing = [n for n in need if n not in names]
if not any(n.startswith("shoal/_shoal.") and n.endswith(".so") for n in names):
    missing.append("shoal/_shoal*.so (the extension)")
if missing:
    sys.exit(f"wheel {sys.argv[1]} lacks: {', '.join(missing)}")
print(f"wheel: {sys.argv[1]} has the extension, the type information and "
      f"{sum(n.startswith('shoal/maps/') for n in names)} map files")
PY

"${python}" -m venv --system-site-packages "${work}/venv"
venv_python="${work}/venv/bin/python"
"${venv_python}" -m pip install --quiet --no-index --no-deps "${wheel}"

# From a folder outside the tree, with nothing pointing into it except the tests themselves
# and the MNIST set the release stage fetched (data/mnist, git-ignored data).
outside="$(mktemp -d)"
trap 'rm -rf "${outside}"' EXIT
unset PYTHONPATH SHOAL_MAPS_DIR
if [ -f data/mnist/train-images-idx3-ubyte ]; then export SHOAL_MNIST_DIR="${repo}/data/mnist"; fi
cd "${outside}"
"${venv_python}" - "${work}/venv" <<'PY'
import sys
from pathlib import Path
import shoal
from shoal import _shoal
venv = Path(sys.argv[1]).resolve()
where = Path(shoal.__file__).resolve()
if venv not in where.parents:
    sys.exit(f"wheel: shoal was imported from {where}, not from the venv {venv}")
maps = Path(_shoal.find_map_file("monster_kong/target.csv")).resolve()
if where.parent not in maps.parents:
    sys.exit(f"wheel: the maps were found in {maps}, not inside the installed package")
print(f"wheel: shoal imported from {where.parent}, maps from {maps.parent.parent}")
PY
"${venv_python}" -m pytest -q -p no:cacheprovider "${repo}/tests/python"
