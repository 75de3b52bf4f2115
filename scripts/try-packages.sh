#!/usr/bin/env bash
# Tries the root README's "depend on one crate" snippet the way a stranger would: in a
# scratch crate outside the workspace, against the packaged .crate files (not the source
# tree), offline. The workspace's dependencies are vendored into a directory source, the
# packaged crates are unpacked beside them, and crates.io is replaced by that directory.
#
# Usage: scripts/try-packages.sh [SCRATCH_DIR]   (default: a temporary folder)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$(mktemp -d)}
mkdir -p "$work"
cd "$root"
cargo package --workspace --exclude xtask --exclude realism-tests --no-verify --allow-dirty -q
vendor="$work/vendor"
rm -rf "$vendor"
cargo vendor -q --versioned-dirs "$vendor" > /dev/null
for c in target/package/*.crate; do
    name=$(basename "$c" .crate)
    case "$name" in xtask-*|realism-tests-*) continue ;; esac
    rm -rf "${vendor:?}/$name"
    tar -xzf "$c" -C "$vendor"
    sum=$(sha256sum "$c" | cut -d' ' -f1)
    printf '{"files":{},"package":"%s"}' "$sum" > "$vendor/$name/.cargo-checksum.json"
done
app="$work/app"
rm -rf "$app"
mkdir -p "$app/src" "$app/.cargo"
cat > "$app/.cargo/config.toml" <<TOML
[source.crates-io]
replace-with = "packaged"
[source.packaged]
directory = "$vendor"
TOML
# The snippet of README.md ("Depending on one crate"), verbatim.
awk '/<!-- snippet:Cargo.toml -->/{f=1;next} /<!-- end -->/{f=0} f' README.md | sed '/^```/d' > "$app/Cargo.toml.deps"
awk '/<!-- snippet:main.rs -->/{f=1;next} /<!-- end -->/{f=0} f' README.md | sed '/^```/d' > "$app/src/main.rs"
# An empty [workspace]: the scratch crate is its own workspace wherever it lies.
{ printf '[package]\nname = "app"\nversion = "0.1.0"\nedition = "2024"\n\n[workspace]\n\n'; cat "$app/Cargo.toml.deps"; } > "$app/Cargo.toml"
cd "$app"
cargo run --offline -q
echo "the README snippet builds and runs against the packaged crates ($app)"
