#!/usr/bin/env bash
# Regenerate the config schema from the settings classes (fracpack.scene), after a
# settings field, default, range or help text changed:
#
#   bash scripts/regenerate-schema.sh
#
# tests/unit/test_scene.py::test_the_schema_file_is_the_generated_one fails until the
# committed workflow/schemas/config.schema.yaml is the generated one. Written under a
# temporary name and renamed, so a failing generation leaves the old file.
set -euo pipefail
cd "$(dirname "$0")/.."
out=workflow/schemas/config.schema.yaml
python -m fracpack.scene > "$out.tmp"
mv "$out.tmp" "$out"
echo "wrote $out"
