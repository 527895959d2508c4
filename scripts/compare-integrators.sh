#!/usr/bin/env bash
# Error against cost of the two integrators on the Sod shock tube.
# Usage: scripts/compare-integrators.sh [path/to/shatter]  (prints a markdown table)
set -euo pipefail
bin=${1:-target/release/shatter}
row() {
  "$bin" validate sod --threads 1 --json "$@" | python3 -c '
import json, sys
d = json.load(sys.stdin)
print("| {} | {:.5f} | {:.2e} | {:.2e} | {} | {} | {:.3f} |".format(
    sys.argv[1], d["l1_density"], abs(d["shock_error_m"]), abs(d["energy_drift_rel"]),
    d["steps"], d["derivative_evaluations"], d["wall_time_s"]))' "$*"
}
echo "| settings | L1(rho) | shock pos. err [m] | energy drift | steps | evaluations | wall [s] |"
echo "|---|---|---|---|---|---|---|"
for c in 0.1 0.2 0.3 0.4 0.6; do row --set time.integrator=leapfrog --set time_step.cfl=$c; done
for r in 1e-2 3e-3 1e-3 3e-4 1e-4; do row --set time.integrator=rk2 --set time_step.rk_rtol=$r --set time_step.cfl=0.6; done
