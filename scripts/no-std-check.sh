#!/usr/bin/env bash
# Host-side proof that zerog-dynamics and zerog-controllers need neither std nor alloc: builds
# tests/no_std_check (a staticlib calling every servo-path function) for the bare-metal
# thumbv7em-none-eabihf target, which has no std and, without a global allocator, no heap.
# A positive control that uses `alloc` must fail to build, or the check proves nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
target=thumbv7em-none-eabihf
rustup target list --installed | grep -qx "$target" || rustup target add "$target"
manifest=tests/no_std_check/Cargo.toml
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}/no-std-check"
cargo build --quiet --release --target "$target" --manifest-path "$manifest"
lib="$CARGO_TARGET_DIR/$target/release/libzerog_no_std_check.a"
if nm "$lib" 2>/dev/null | grep -qE ' U (__rust_alloc|__rust_dealloc|__rg_alloc|malloc|free)$'; then
  echo "no-std check: $lib references an allocator"; exit 1
fi
if cargo build --quiet --release --target "$target" --manifest-path "$manifest" --features positive-control 2>/dev/null; then
  echo "no-std check: the positive control (a Vec) built without an allocator: the check is blind"; exit 1
fi
echo "no-std check: dynamics and controllers build for $target without std or alloc (positive control rejected)"
