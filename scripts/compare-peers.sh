#!/usr/bin/env bash
# Compare our id maps with the independent peers of ../shared/peers (development only; tests
# and CI never need it). Set-up once, as ../shared/peers/README.md says:
#   python3 -m venv .venv-peers && .venv-peers/bin/pip install -r ../shared/peers/requirements.txt
#   apt-get install -y libgl1-mesa-dri libegl-mesa0 libegl1
# Usage: [METHODS="zbuffer raycast"] scripts/compare-peers.sh [WIDTHxHEIGHT] [SCENE.toml ...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
peers=$root/../shared/peers
py=${PEERS_PYTHON:-$root/.venv-peers/bin/python}
size=${1:-512x512}; shift || true
w=${size%x*}; h=${size#*x}
scenes=("$@"); [ ${#scenes[@]} -gt 0 ] || scenes=("$root"/../shared/models/*.toml)
out=$root/out/peers; mkdir -p "$out"
cargo build -q --release -p xtask
# Every registered method but brute force (the same hits as raycast, far slower), the
# boolean operations (no scene of ../shared/models has one) and the approximate depth sort
# (its mismatches are measured by `cargo xtask bench depth-sort`), or $METHODS.
methods=${METHODS:-$("$root/target/release/xtask" methods | grep -v -e '^raycast-brute$' -e '-csg$' -e '^depth-sort$')}
for s in "${scenes[@]}"; do
  n=$(basename "$s" .toml)
  "$py" "$peers/ref_ids.py" "$s" --backend gl --width "$w" --height "$h" --out "$out/$n.$size.gl.png" >/dev/null
  for m in $methods; do
    printf '%-16s %-16s ' "$n" "$m"
    if ! err=$("$root/target/release/xtask" render "$s" --method "$m" --width "$w" --height "$h" \
      -o "$out/$n.$size.$m.png" --ids "$out/$n.$size.$m.ids.png" 2>&1 >/dev/null); then
      echo "not run: $(echo "$err" | tail -1)"   # outside the method's domain
      continue
    fi
    "$py" "$peers/compare_ids.py" "$out/$n.$size.$m.ids.png" "$out/$n.$size.gl.png" "$s" \
      --diff "$out/$n.$size.$m.diff.png" | head -1
  done
done
