#!/usr/bin/env bash
# The best causal controller from the CG's accelerometer and an angle-of-attack vane, against
# the vane's position on the fuselage (README, "The best causal controller"): sweeps/paper_gla.toml
# at flight point 8 in the gusts H = 9, 50 and 107 m up and down, 12 taps 0.06 s apart, one
# `downwash gla` per position, then one table and its figure.
#
# Usage: sweeps/vane_study.sh OUT [X ...]   (X: body x of the vane [m], default 14 9 5 2;
#        the wing root's leading edge is at x = 14 m, the nose at 0)
# Environment: DOWNWASH, the binary (default: downwash on the PATH).
# About 3-7 minutes per position on 2 cores.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:?usage: vane_study.sh OUT [X ...]}"
shift
if [ $# -gt 0 ]; then positions=("$@"); else positions=(14 9 5 2); fi
downwash="${DOWNWASH:-downwash}"
mkdir -p "$out"

# The paper study's spec at flight point 8 with three gradients and the sensors `$1`.
spec() {
  sed -e "s#aircraft = \"aircraft/uharw.toml\"#aircraft = \"$here/aircraft/uharw.toml\"#" \
      -e 's#flight_points = "all"#flight_points = [8]#' \
      -e 's#^gradients_m = .*#gradients_m = [9.0, 50.0, 107.0]#' \
      -e "s#^sensors = .*#sensors = $1#" \
      "$here/paper_gla.toml"
}

# The value of column `$2` in the one data row of the CSV `$1` (quoted cells, which may hold
# commas, are blanked first: the columns read here are numbers).
column() {
  sed 's/"[^"]*"//g' "$1" |
    awk -F, -v name="$2" -v file="$1" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) k = i }
                          NR == 2 && k { print $k }
                          END { if (!k) { print file ": no column " name > "/dev/stderr"; exit 1 } }'
}

spec '["nz_cg"]' > "$out/spec_nz_cg.toml"
"$downwash" gla "$out/spec_nz_cg.toml" --out "$out/nz_cg" --force
alone="$(column "$out/nz_cg/causal.csv" reduction_causal_pct)"

table="$out/vane.csv"
echo "vane_x_m,reduction_controller_pct,reduction_causal_pct,reduction_nz_cg_pct,reduction_preview_pct,disk_margin,causal_status" > "$table"
for x in "${positions[@]}"; do
  spec "[\"nz_cg\", \"vane:$x\"]" > "$out/spec_vane_$x.toml"
  "$downwash" gla "$out/spec_vane_$x.toml" --out "$out/vane_$x" --force
  csv="$out/vane_$x/causal.csv"
  law="$(column "$csv" reduction_controller_pct)"
  causal="$(column "$csv" reduction_causal_pct)"
  preview="$(column "$csv" reduction_preview_pct)"
  margin="$(column "$csv" disk_margin)"
  status="$(column "$csv" causal_status)"
  echo "$x,$law,$causal,$alone,$preview,$margin,$status" >> "$table"
done

# The tuned law (the same at every position: it reads the CG alone) is in the table, not the
# figure, where it would squeeze the other lines into a few pixels.
"$downwash" plot "$table" --x vane_x_m \
  --y "reduction_preview_pct=preview ceiling,reduction_causal_pct=causal: nz_cg and the vane,reduction_nz_cg_pct=causal: nz_cg alone" \
  --title "At flight point 8, gusts H = 9, 50, 107 m up and down: the worst gust's RBM increment reduced [%] against the vane's position [m] (wing root leading edge at x = 14 m)" \
  --x-label "vane position, body x [m]" --y-label "worst-gust RBM increment reduced [%]" \
  --out "$out/vane.svg"
