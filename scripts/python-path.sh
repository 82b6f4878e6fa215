#!/usr/bin/env bash
# Makes the Python module built in BUILD/python (default: build) importable by Debian's python3:
# writes celldry.pth, holding that folder's path, into the site-packages folder (the system's
# /usr/local/lib/python3.*/dist-packages as root, the user's own otherwise). Run again after
# moving the checkout; remove the file to undo.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
package="$(cd "$build/python" && pwd)"
if [ ! -f "$package/celldry/__init__.py" ]; then
  echo "python-path.sh: $package/celldry is not built (cmake --build $build)" >&2
  exit 1
fi
python=/usr/bin/python3
if [ "$(id -u)" -eq 0 ]; then
  site="$($python -c 'import sysconfig; print(sysconfig.get_path("purelib"))')"
else
  site="$($python -m site --user-site)"
fi
mkdir -p "$site"
tmp="$(mktemp "$site/.celldry.pth.XXXXXX")"
echo "$package" > "$tmp"
mv "$tmp" "$site/celldry.pth"
(cd / && $python -c "import celldry; print('python3: import celldry', celldry.__version__, 'from', celldry.__file__)")
