#!/usr/bin/env bash
# Installs the Debian packages ssaoval needs, in parts. This is the only
# place the dependency list lives: README, the main job, the test command
# and .ci/run call it, each for the parts it needs.
#
#   bash scripts/setup.sh [PART...]     (no part: runtime)
#
#   runtime  build ssaoval and run it: the main job (scripts/run.sh), a
#            sweep, report, gate or tune of your own
#   tests    what the test command adds: independent readers of our files,
#            a browser, a Slurm cluster, GNU parallel, libFuzzer, the glTF
#            corpus and the Khronos validator (npm, pinned by its lock file)
#   engines  the worked examples of an external renderer (scripts/engines/:
#            Blender's Cycles and EEVEE) and their tests
#
# `--engines` (the older spelling) means runtime, tests and engines.
# Idempotent: packages already present are left as they are.
set -euo pipefail

runtime=(
  build-essential cmake pkg-config
  libembree-dev        # reference/: ray-cast ground truth
  libosmesa6-dev       # ssao/: OpenGL on llvmpipe, offscreen
  libegl-dev libegl-mesa0  # ssao/: the EGL backend (headers; Mesa's EGL for its tests)
  libtinygltf-dev      # scenes/: glTF loading
  libdraco-dev         # scenes/: KHR_draco_mesh_compression (decoding, in the loader only)
  libstb-dev           # scenes/: stb for libtinygltf, linked ahead of the Draco archive
  libopenimageio-dev   # image/: PNG I/O
  openimageio-tools    # OpenImageIO's CMake config names its tools (iconvert): without them
                       # find_package(OpenImageIO) fails; tests read our files with iinfo/idiff
  libopenexr-dev       # image/: EXR I/O (C API)
  libcjson-dev         # settings files (sweep, gate) and JSON outputs
  libnlopt-dev         # runner/tune.c: derivative-free optimisers (ssaoval tune)
  gnuplot-nox          # reports/: plots
)
tests=(
  assimp-testmodels    # tests/: third-party glTF corpus; scenes/real/ comes from it
  assimp-utils         # scripts/convert-scenes.sh: the IFC house to glTF
  python3              # tests/: independent checks (corpus counts)
  python3-yaml         # tests/ci_examples.sh: the CI examples' steps read from their YAML
  git                  # tests/ci_examples.sh: a local remote, its base and pull-request branches
  libxml2-utils        # tests/: xmllint checks the gate's JUnit against tests/junit/
  chromium             # tests/: the HTML report loaded in a real, headless browser
  parallel             # tests/: shards of a sweep run through GNU parallel, then merged
  slurmctld slurmd slurm-client munge  # tests/slurm.sh: README's Slurm job array on a one-node
                                       # cluster the test starts itself (its own ports and key)
  clang libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer
)
engines=(
  blender            # scripts/engines/blender_ao.py: Cycles' and EEVEE's AO
  python3-numpy      # Blender's glTF importer
  xvfb xauth         # EEVEE needs a display: xvfb-run gives it one (llvmpipe)
)

parts=("$@")
[ "${#parts[@]}" -eq 0 ] && parts=(runtime)
[ "${parts[*]}" = --engines ] && parts=(runtime tests engines)
packages=()
want_npm=0
for part in "${parts[@]}"; do
  case "$part" in
    runtime) packages+=("${runtime[@]}") ;;
    tests)
      packages+=("${tests[@]}")
      want_npm=1
      # Node.js and npm run the Khronos glTF validator (tests/validator.sh);
      # a machine that already has them (from Debian or elsewhere) keeps its own.
      command -v npm > /dev/null || packages+=(nodejs npm) ;;
    engines) packages+=("${engines[@]}") ;;
    *) echo "setup: unknown part '$part' (runtime, tests, engines)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages of ${parts[*]} present"
else
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# npm packages, pinned by their lock file: the Khronos glTF validator.
if [ "$want_npm" = 1 ]; then
  validator="$(cd "$(dirname "$0")/.." && pwd)/tests/validator"
  stamp="$validator/node_modules/.ssaoval-installed-lock"
  if ! cmp -s "$validator/package-lock.json" "$stamp"; then
    (cd "$validator" && npm ci --no-audit --no-fund --loglevel=error)
    cp "$validator/package-lock.json" "$stamp"
  fi
  echo "setup: npm packages of tests/validator present"
fi
