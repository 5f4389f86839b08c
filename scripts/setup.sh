#!/usr/bin/env bash
# Bring <repo>/.venv up to date, idempotently:
#   1. venv          create it with python3 if absent (or broken)
#   2. requirements  pip install -r requirements.txt -r requirements-build.txt (when they changed)
#   2b. kernels      compile the cores' numba kernels into build/numba-cache/<key> (in the
#                    background from the moment their five dependencies are in, beside the
#                    rest; when the compiled modules changed)
#   3. msgs          build + install the interface packages with plain CMake (when their source
#                    or the requirements changed): the vendored msgs_vendor/tf2_msgs (build dir
#                    build/msgs-tf2_msgs), then edl_msgs from msgs/ (build dir build/msgs)
#   4. project       pip install -e . (when pyproject.toml or the set of packages changed)
#   5. bytecode      byte-compile the venv's modules (when steps 2-4 changed something) and
#                    the project's (each time; up-to-date files are skipped)
# Each step keeps a hash stamp in .venv/.edl-stamps/; a run with nothing changed does no work.
# Full output of each step goes to build/setup-logs/<step>.log; on failure the tail is printed.
# Env: PYTHON (default python3) = interpreter for a new venv; SETUP_FORCE=1 redoes every step.
set -euo pipefail
set -o errtrace

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
VPY="$VENV/bin/python"
STAMPS="$VENV/.edl-stamps"
BUILD_DIR="$ROOT/build/msgs"
LOG_DIR="$ROOT/build/setup-logs"
PYTHON="${PYTHON:-python3}"
# Bump a recipe version when the way a step is done changes, so that step is redone.
RECIPE_REQ=1
RECIPE_MSGS=1
RECIPE_PROJECT=1
RECIPE_BYTECODE=1

T0=$(date +%s%N)
STEP="start"
LOG=""

say() { printf '[setup] %s\n' "$*"; }
elapsed() { # seconds since $1 (ns), one decimal
    local now; now=$(date +%s%N)
    awk -v a="$1" -v b="$now" 'BEGIN { printf "%.1f", (b - a) / 1e9 }'
}
on_error() {
    local rc=$?
    trap - ERR
    if [[ -n "${KERNELS_PID:-}" ]]; then # a failed step: the background compile stops too
        kill "$KERNELS_PID" 2>/dev/null || true
    fi
    {
        printf '[setup] FAILED in step "%s" (exit %s) after %ss\n' "$STEP" "$rc" "$(elapsed "$T0")"
        if [[ -n "$LOG" && -s "$LOG" ]]; then
            printf '[setup] last lines of %s:\n' "$LOG"
            tail -n 40 "$LOG" | sed 's/^/    /'
        fi
    } >&2
    exit "$rc"
}
trap on_error ERR

begin() { # begin STEP: enter a step (no log yet: a step with nothing to do keeps the old one)
    STEP="$1"
    LOG=""
}
work() { # the current step has work to do: start its log afresh
    LOG="$LOG_DIR/$STEP.log"
    : >"$LOG"
}
run() { # run CMD...: run a command of the current step, output to its log
    printf '+ %s\n' "$*" >>"$LOG"
    "$@" >>"$LOG" 2>&1
}
stamp_ok() { [[ -f "$STAMPS/$1" && "$(cat "$STAMPS/$1")" == "$2" ]]; }
stamp_set() { mkdir -p "$STAMPS" && printf '%s\n' "$2" >"$STAMPS/$1"; }
hash_files() { # hash of the given files' names and contents (missing files count as empty)
    local f
    for f in "$@"; do
        printf '%s\n' "$f"
        if [[ -f "$f" ]]; then sha256sum <"$f"; fi
    done | sha256sum | cut -d' ' -f1
}

cd "$ROOT"
mkdir -p "$LOG_DIR"

# One set-up at a time per clone (two `make` runs in parallel would trample each other).
exec 9>"$ROOT/build/.setup.lock"
if ! flock -n 9; then
    say "another set-up is running in this clone; waiting for it"
    flock 9
fi

# ---------------------------------------------------------------- 0. tools
STEP="tools"
for tool in cmake make cc c++ sha256sum; do
    if ! command -v "$tool" >/dev/null 2>&1; then
        echo "[setup] FAILED in step \"tools\": '$tool' not found (Debian: apt-get install cmake g++ make)" >&2
        exit 1
    fi
done

# ---------------------------------------------------------------- 1. venv
begin venv
if [[ -x "$VPY" ]] && "$VPY" -c 'import sys' >/dev/null 2>&1; then
    say "venv: ok ($VENV)"
else
    if [[ -e "$VENV" ]]; then
        say "venv: $VENV is broken; recreating"
        rm -rf "$VENV"
    fi
    work
    run "$PYTHON" -c 'import sys; v = sys.version_info[:2]; sys.exit(0 if (3, 11) <= v < (3, 14) else f"need CPython 3.11-3.13 (pins verified on 3.11), {sys.executable} is {v}")'
    t=$(date +%s%N)
    run "$PYTHON" -m venv "$VENV"
    say "venv: created with $("$VPY" -c 'import sys; print(sys.version.split()[0])') in $(elapsed "$t")s"
fi

# ---------------------------------------------------------------- 2b. kernels
# The cores' numba kernels compiled into their cache (edl_bench.precompile; about 2 min of
# one core on a fresh clone), in the background and waited for at the end: the tests'
# workers and the bench's nodes then load them, instead of each compiling the same ones
# side by side. It needs only KERNEL_DEPS, so a fresh venv installs those first and starts
# it there, beside the rest of the requirements and the interface build. Stamped with the
# cache's folder, whose name is the key of the compiled modules' sources (edl_core.jit),
# and with the requirements' hash: an edit there, or new pins, compile again. (Called
# inside step 2, once REQ_HASH is known.)
KERNEL_DEPS=(numpy scipy numba llvmlite pyyaml)
KERNELS_PID=""
KERNELS_STARTED=0
start_kernels() {
    local step="$STEP" log="$LOG"
    KERNELS_STARTED=1
    begin kernels
    KERNELS_KEY="$(cd "$ROOT" && "$VPY" -m edl_bench.precompile --key)"
    # the stamp: the cache folder and the pins (new numba or numpy pins compile again)
    local want="$KERNELS_KEY-$REQ_HASH"
    if [[ -z "$KERNELS_KEY" ]]; then
        say "kernels: compiling is off (EDL_NO_JIT or NUMBA_DISABLE_JIT); nothing to cache"
    elif [[ "${SETUP_FORCE:-0}" != 1 ]] && stamp_ok kernels "$want" && [[ -d "$KERNELS_KEY" ]]; then
        say "kernels: up to date"
    else
        work
        KERNELS_LOG="$LOG"
        say "kernels: compiling in the background (log: build/setup-logs/kernels.log)"
        KERNELS_T=$(date +%s%N)
        rm -f "$STAMPS/kernels"
        (
            trap - ERR
            cd "$ROOT"
            exec "$VPY" -m edl_bench.precompile
        ) >>"$LOG" 2>&1 &
        KERNELS_PID=$!
        KERNELS_STAMP="$want"
    fi
    STEP="$step"
    LOG="$log"
}

# ---------------------------------------------------------------- 2. requirements
begin requirements
REQ_HASH="$(hash_files requirements.txt requirements-build.txt)-r$RECIPE_REQ"
if [[ "${SETUP_FORCE:-0}" != 1 ]] && stamp_ok requirements "$REQ_HASH"; then
    say "requirements: up to date"
else
    work
    say "requirements: installing (pip; log: build/setup-logs/requirements.log)"
    t=$(date +%s%N)
    rm -f "$STAMPS/requirements"
    # --no-compile: no .pyc written for every module of every wheel at install (25 s of the
    # 63 s here); step 5 byte-compiles them, on both cores, beside the kernels' compile.
    # The compile's own dependencies first, at their pins, and the compile started on them.
    pins=()
    for dep in "${KERNEL_DEPS[@]}"; do
        pins+=("$(grep -ihE "^${dep}==" requirements.txt requirements-build.txt | head -n 1)")
        if [[ -z "${pins[-1]}" ]]; then
            echo "[setup] FAILED in step \"requirements\": no '$dep==' pin in requirements*.txt (the kernels' compile needs it)" >&2
            exit 1
        fi
    done
    run "$VPY" -m pip install --no-input --disable-pip-version-check --no-compile "${pins[@]}"
    start_kernels
    run "$VPY" -m pip install --no-input --disable-pip-version-check --no-compile \
        -r requirements.txt -r requirements-build.txt
    run "$VPY" -m pip check
    stamp_set requirements "$REQ_HASH"
    say "requirements: installed in $(elapsed "$t")s"
fi
if [[ "$KERNELS_STARTED" != 1 ]]; then
    start_kernels
fi

# ---------------------------------------------------------------- 3. msgs
# Interface packages built with plain CMake into the venv: the vendored standard ones that
# have no wheel (msgs_vendor/<pkg>, e.g. tf2_msgs), then the bench's own (msgs/, edl_msgs).
# Each has its own stamp (msgs-<pkg>, or msgs for edl_msgs) and build dir (build/msgs-<pkg>).

patch_cmake() { # point the wheels' exported CMake files at this interpreter (idempotent)
    # The wheels' exported CMake files hard-code the wheel build host's Python and numpy
    # include dirs (/opt/python/cp3XX-cp3XX/...): point them at this interpreter's. Idempotent:
    # a patched file no longer matches. Re-run after every pip install (pip restores them).
    run "$VPY" - "$VENV" <<'PYEOF'
import pathlib, re, sys, sysconfig
import numpy
venv = pathlib.Path(sys.argv[1])
py_inc = sysconfig.get_paths()["include"]
np_inc = numpy.get_include()
pat_np = re.compile(r'/opt/python/[^;"\s]*?/site-packages/numpy/(?:_core|core)/include')
pat_py = re.compile(r'/opt/python/[^;"\s/]+/include/python3\.\d+t?')
patched = 0
for f in sorted((venv / "share").glob("*/cmake/*.cmake")):
    text = f.read_text()
    if "/opt/python/" not in text:
        continue
    new = pat_py.sub(py_inc, pat_np.sub(np_inc, text))
    if new != text:
        f.write_text(new)
        patched += 1
print(f"patched {patched} CMake file(s): python include -> {py_inc}, numpy include -> {np_inc}")
PYEOF
}

build_interfaces() { # build_interfaces PKG SRC_DIR STAMP BUILD_DIR SMOKE_PYTHON
    local pkg="$1" src="$2" stamp="$3" bdir="$4" smoke="$5"
    begin "$stamp"
    local src_hash
    src_hash="$(cd "$src" && find . -type f -not -name '*~' -print0 | LC_ALL=C sort -z |
        xargs -0 sha256sum | sha256sum | cut -d' ' -f1)"
    local want="$src_hash-$REQ_HASH-r$RECIPE_MSGS"
    if [[ "${SETUP_FORCE:-0}" != 1 ]] && stamp_ok "$stamp" "$want" &&
        [[ -f "$VENV/share/$pkg/package.xml" ]]; then
        say "$stamp: up to date"
        return 0
    fi
    work
    say "$stamp: building $pkg with CMake (log: build/setup-logs/$stamp.log)"
    local t
    t=$(date +%s%N)
    rm -f "$STAMPS/$stamp"
    patch_cmake

    # A build dir configured for another source/prefix, or before the wheels changed, is stale.
    if [[ -f "$bdir/CMakeCache.txt" ]]; then
        if ! grep -qxF "CMAKE_HOME_DIRECTORY:INTERNAL=$src" "$bdir/CMakeCache.txt" ||
            ! grep -qxF "CMAKE_INSTALL_PREFIX:PATH=$VENV" "$bdir/CMakeCache.txt" ||
            [[ "$(cat "$bdir/.edl-req-hash" 2>/dev/null)" != "$REQ_HASH" ]]; then
            run rm -rf "$bdir"
        fi
    fi
    mkdir -p "$bdir"
    printf '%s\n' "$REQ_HASH" >"$bdir/.edl-req-hash"

    # The wheels' libraries are found through LD_LIBRARY_PATH; the guard variable keeps the
    # venv's bootstrapper .pth from re-executing the Python processes that CMake starts.
    local ROSENV=(env "LD_LIBRARY_PATH=$VENV/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" _ROS_WHEELS_BOOTSTRAP_COMPLETE=1)
    run "${ROSENV[@]}" cmake -S "$src" -B "$bdir" \
        -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_PREFIX_PATH="$VENV" \
        -DCMAKE_INSTALL_PREFIX="$VENV" \
        -DPython3_EXECUTABLE="$VPY" \
        -DBUILD_TESTING=OFF
    run "${ROSENV[@]}" cmake --build "$bdir" --parallel "$(nproc)"
    # Drop what the previous install put in the venv (a removed .msg must not linger).
    if [[ -f "$bdir/install_manifest.txt" ]]; then
        while IFS= read -r f; do
            case "$f" in "$VENV"/*) rm -f -- "$f" ;; esac
        done <"$bdir/install_manifest.txt"
    fi
    run "${ROSENV[@]}" cmake --install "$bdir"

    # Smoke test in a fresh process, as the nodes will run (the bootstrapper sets LD_LIBRARY_PATH).
    run env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE "$VPY" -c "$smoke"
    stamp_set "$stamp" "$want"
    say "$stamp: built and installed in $(elapsed "$t")s"
}

build_interfaces tf2_msgs "$ROOT/msgs_vendor/tf2_msgs" msgs-tf2_msgs "$ROOT/build/msgs-tf2_msgs" \
    'import rclpy, tf2_msgs.msg as m; from rclpy.serialization import serialize_message; print("tf2_msgs:", len(serialize_message(m.TFMessage())), "bytes for an empty TFMessage")'
build_interfaces edl_msgs "$ROOT/msgs" msgs "$BUILD_DIR" \
    'import rclpy, edl_msgs.msg as m; from rclpy.serialization import serialize_message; print("edl_msgs:", len(serialize_message(m.MultiBodyState())), "bytes for an empty MultiBodyState")'

# ---------------------------------------------------------------- 4. project
begin project
# The editable install maps the top-level packages (and namespace dirs) it found at install
# time: hash the top-level folders and their __init__.py files too, so a new one reinstalls.
PKGS="$(for d in */ */__init__.py; do if [[ -e "$d" ]]; then printf '%s\n' "$d"; fi; done)"
PROJ_HASH="$(hash_files pyproject.toml setup.cfg setup.py)-$(printf '%s' "$PKGS" | sha256sum | cut -d' ' -f1)-r$RECIPE_PROJECT"
if [[ "${SETUP_FORCE:-0}" != 1 ]] && stamp_ok project "$PROJ_HASH" && [[ -x "$VENV/bin/edl" ]]; then
    say "project: up to date"
else
    work
    say "project: pip install -e . (log: build/setup-logs/project.log)"
    t=$(date +%s%N)
    rm -f "$STAMPS/project"
    run "$VPY" -m pip install --no-input --disable-pip-version-check --no-compile \
        --no-deps --no-build-isolation -e .
    stamp_set project "$PROJ_HASH"
    say "project: installed in $(elapsed "$t")s"
fi

# ---------------------------------------------------------------- 5. bytecode
# The venv's modules and the project's byte-compiled (.pyc). pip installs with
# --no-compile (above), and Python writes no .pyc at import where PYTHONDONTWRITEBYTECODE
# is set (this machine sets it): every process then compiled every module it
# imported from source, each time. Measured on a clean clone: `import edl_bench.inprocess`
# 1.6 s against 0.65 s, the in-process drop 4.95 s against 3.26 s. The venv's part is
# stamped (the requirements, the interface packages, the project install: 13 s of two
# cores); the project's own packages are checked every time (0.6 s: up-to-date files
# skipped). It runs beside the kernels' compile.
begin bytecode
BYTE_HASH="$({ cat "$STAMPS"/requirements "$STAMPS"/msgs* "$STAMPS"/project 2>/dev/null || true; } | sha256sum | cut -d' ' -f1)-r$RECIPE_BYTECODE"
# the venv's one or two module folders (purelib, and platlib where it differs)
mapfile -t SITE < <("$VPY" -c 'import sysconfig; p = sysconfig.get_paths(); print(*dict.fromkeys((p["purelib"], p["platlib"])), sep="\n")')
PROJECT_DIRS=(edl_core edl_ros edl_bench sim_node radar_node fsw_node fault_node tests)
if [[ "${SETUP_FORCE:-0}" != 1 ]] && stamp_ok bytecode "$BYTE_HASH"; then
    "$VPY" -m compileall -q -j 0 "${PROJECT_DIRS[@]}" >/dev/null 2>&1 || true
    say "bytecode: up to date"
else
    work
    t=$(date +%s%N)
    rm -f "$STAMPS/bytecode"
    # a third-party file that does not compile (a template, an old test) is that
    # package's, not an error of the set-up: its failures stay in the log
    run "$VPY" -m compileall -q -j 0 "${SITE[@]}" "${PROJECT_DIRS[@]}" || true
    stamp_set bytecode "$BYTE_HASH"
    say "bytecode: compiled in $(elapsed "$t")s"
fi

if [[ -n "$KERNELS_PID" ]]; then
    STEP="kernels"
    LOG="$KERNELS_LOG"
    wait "$KERNELS_PID"
    KERNELS_PID=""
    stamp_set kernels "$KERNELS_STAMP"
    say "kernels: compiled in $(elapsed "$KERNELS_T")s ($(tail -n 1 "$LOG"))"
fi

STEP="done"
LOG=""
say "done in $(elapsed "$T0")s"
