#!/usr/bin/env bash
# The main job: reproduce the paper into a results folder (default: results/).
# Usage: bash scripts/reproduce.sh [OUT_DIR]
source "$(dirname "${BASH_SOURCE[0]}")/_setup.sh"
OUT="${1:-results}"
echo "==> frictionlab reproduce --out $OUT"
frictionlab reproduce --out "$OUT"
