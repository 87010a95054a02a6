# Sourced by tools/run and tools/test: system packages, then a local .venv with noisefx in it.
# NOISEFX_PYTHON picks the interpreter (default python3, must be >= 3.11).

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
# glslang-tools: glslangValidator, the reference compiler tests/test_reference_compiler.py runs
DEB_PACKAGES=(libegl1 libegl-mesa0 libgl1 libglx-mesa0 libgl1-mesa-dri libosmesa6 xvfb xauth
              libx11-6 libxrandr2 libxinerama1 libxcursor1 libxi6 libxext6 libxrender1
              glslang-tools)

say() { echo "noisefx: $*" >&2; }

ensure_system_packages() {
    command -v dpkg-query >/dev/null 2>&1 || return 0   # not Debian/Ubuntu: nothing we can check
    local missing=()
    for pkg in "${DEB_PACKAGES[@]}"; do
        dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" \
            || missing+=("$pkg")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    if [ "$(id -u)" -eq 0 ]; then
        say "installing ${missing[*]}"
        apt-get update -q >&2
        DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
            "${missing[@]}" >&2
    else
        say "missing system packages; run: sudo apt-get install ${missing[*]}"
    fi
}

ensure_venv() {
    local python="${NOISEFX_PYTHON:-python3}"
    if [ ! -x "$VENV/bin/python" ]; then
        "$python" -c 'import sys; assert sys.version_info >= (3, 11)' 2>/dev/null || {
            say "$python is older than 3.11 (tomllib); set NOISEFX_PYTHON"; exit 2; }
        say "creating $VENV"
        "$python" -m venv "$VENV"
    fi
    # reinstall when pyproject.toml changed since the last install
    local stamp="$VENV/.noisefx-installed" want
    want="$(cat "$ROOT/pyproject.toml" "$ROOT/setup.py" | sha256sum | cut -d' ' -f1)"
    if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
        say "installing noisefx (editable) and its test, bench, report, demo and video extras into $VENV"
        "$VENV/bin/python" -m pip install -q --upgrade pip >&2
        "$VENV/bin/python" -m pip install -q -e "$ROOT[test,bench,report,demo,video]" >&2
        echo "$want" > "$stamp"
    fi
}
