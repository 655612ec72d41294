#!/usr/bin/env bash
# Writes the seed inputs of every fuzz target into fuzz/corpus/<target>/ (from the presets, the
# examples and the built-in cycles, each also with a BOM and with CRLF line endings), for a
# first campaign; `run-all.sh` minimises the corpora after each run. Usage: fuzz/seed.sh
set -euo pipefail
cd "$(dirname "$0")/.."
c=fuzz/corpus
mkdir -p "$c"/{vehicle_toml,cycle_csv,measurement_csv,bench_toml,rig_toml,xil_bench_toml}

seed() { # target name file [head-lines]
    local t=$1 n=$2 f=$3 lines=${4:-}
    if [ -n "$lines" ]; then head -n "$lines" "$f" > "$c/$t/$n"; else cp "$f" "$c/$t/$n"; fi
    { printf '\xef\xbb\xbf'; cat "$c/$t/$n"; } > "$c/$t/$n.bom"
    sed 's/$/\r/' "$c/$t/$n" > "$c/$t/$n.crlf"
}
for f in crates/tractive/src/presets/*.toml examples/vehicles/*.toml; do
    case $f in
        *rig*) seed rig_toml "$(basename "$f")" "$f";;
        */presets/bench_*) seed xil_bench_toml "$(basename "$f")" "$f";;
        *) seed vehicle_toml "$(basename "$f")" "$f";;
    esac
done
for f in crates/tractive/data/cycles/*.csv; do seed cycle_csv "$(basename "$f")" "$f" 30; done
for f in examples/bench/*.csv; do seed measurement_csv "$(basename "$f")" "$f" 30; done
for f in examples/bench/*.toml; do seed bench_toml "$(basename "$f")" "$f"; done
printf 'time_s,speed_kmh,grade_pct\n0,0,0\n1,3.6,1\n2,7.2,-1\n' > "$c/cycle_csv/kmh-pct.csv"
printf 'distance_m,elevation_m\n0,100\n100,101\n250,99\n' > "$c/cycle_csv/elevation.csv"
printf 'Time [s], Speed (km/h), grade_deg\n0,0,0\n1,"3.6",1\n' > "$c/cycle_csv/brackets.csv"
printf '# logged\ntime [s], Throttle [%%], brake\n0, 0, 0\n2, 50, 0.5\n' > "$c/measurement_csv/pedals.csv"
printf 'time_s,throttle,brake\n0,0.1,0\n1,0.3,0\n2,0,0.4\n' > "$c/measurement_csv/pedals-fraction.csv"
printf 'time_s,q_current_ref_a,d_current_ref_a,load_torque_nm\n0,10,0,1\n0.5,20,-5,2\n' > "$c/measurement_csv/pmsm-refs.csv"
r=crates/tractive/src/presets/elba_rig.toml
sed -e 's/^motor_sprocket_teeth.*/ratio = 2.0/' -e '/^roller_sprocket_teeth/d' "$r" > "$c/rig_toml/chain-ratio.toml"
sed -e 's/^model = "given"/model = "hollow_cylinder"/' -e 's/^inertia_kgm2 = .*/mass_kg = 2.5\ninner_radius_m = 0.02/' "$r" > "$c/rig_toml/hollow-roller.toml"
{ cat "$r"; printf '\n[contact.slip]\nslip_stiffness = 15.0\nadhesion_coefficient = 0.7\nspeed_floor_mps = 0.5\n'; } > "$c/rig_toml/slip.toml"
x=crates/tractive/src/presets/bench_pmsm.toml
sed 's/^torque_constant_nm_per_a = 0.04533 .*/back_emf_line_rms_v_per_krpm = 4.75/' "$x" > "$c/xil_bench_toml/ke-reading.toml"
sed '/^\[coupling\]/,/^damping_nm_s_per_rad/d' "$x" > "$c/xil_bench_toml/no-coupling.toml"
sed 's/^voltage_v = 37.3.*/voltage_v = nan/' "$x" > "$c/xil_bench_toml/nan-bus.toml"
