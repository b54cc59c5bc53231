#!/usr/bin/env bash
# Fresh machine → a lighting estimate: installs what the project needs (scripts/setup.sh),
# builds the release library and CLI, and runs the main job on the embedded default model:
# the bundled example frame in, SH27 + dominant light out, and a preview picture
# (input | diffuse sphere lit by the estimate | irradiance map) at target/preview.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo build --release --workspace   # libenvlight (root crate) + the envlight CLI (lab/)
./target/release/envlight estimate examples/frame.png --preview target/preview.png
echo "preview written to target/preview.png"
