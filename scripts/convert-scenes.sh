#!/usr/bin/env bash
# Makes the bundled real scenes (scenes/real/) from third-party files in
# Debian's assimp-testmodels, with Debian's assimp-utils (scripts/setup.sh
# installs both): an IFC house converted to glTF binary, and a glTF engine
# model copied as it is. Run it again to refresh them; scenes/real/README.md
# says where each comes from and under which licence.
set -euo pipefail
cd "$(dirname "$0")/.."
models=/usr/share/assimp/models
out=scenes/real
mkdir -p "$out"
# The FZK house (KIT/IAI), IFC 2x3: walls, doors, windows, stairs, furniture.
assimp export "$models/IFC/AC14-FZK-Haus.ifc" "$out/fzk_haus.glb" -fglb2 > /dev/null
# Khronos' 2CylinderEngine sample (740 units wide, rotated nodes, no extras).
cp "$models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb" "$out/engine_2cyl.glb"
echo "wrote $out/fzk_haus.glb $out/engine_2cyl.glb"
