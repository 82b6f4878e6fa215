#!/usr/bin/env bash
# The command line refuses bad input with exit code 2 and a message naming the key and value,
# and writes no result file.
set -u
exe="$1"; tmp="$2"
rm -rf "$tmp"; mkdir -p "$tmp"
fail=0
expect() {  # expect CODE PATTERN -- ARGS...
  local code="$1" pattern="$2"; shift 3
  local out rc
  out=$("$exe" "$@" --out "$tmp/out" 2>&1); rc=$?
  if [ "$rc" -ne "$code" ]; then echo "FAIL: '$*' exited $rc, expected $code: $out"; fail=1; fi
  if ! grep -q -- "$pattern" <<<"$out"; then echo "FAIL: '$*' output lacks '$pattern': $out"; fail=1; fi
}
expect 2 "cell.radius_um = -5" -- run apple --set cell.radius_um=-5
expect 2 "did you mean 'cell.turgor_kpa'" -- run apple --set cell.turgor_kp=100
expect 2 "limit pressure" -- run apple --set cell.turgor_kpa=5000 --set cell.osmotic_potential_kpa=-5000
expect 2 "moisture" -- run apple --moisture 1.5
expect 2 "neither a preset" -- run banana
expect 2 "numerics.time_step_s" -- run apple --set numerics.time_step_s=1e-7
expect 2 "cell.n_wall = 0" -- run apple --set cell.n_wall=0
expect 2 "cell.wall_thickness_um = 0" -- run apple --set cell.wall_thickness_um=0
expect 2 "cell.shear_modulus_mpa = -1" -- run apple --set cell.shear_modulus_mpa=-1
expect 2 "finite" -- run apple --set cell.radius_um=inf
expect 2 "moisture" -- run apple --moisture 0
expect 2 "osmotic" -- run apple --set cell.osmotic_potential_kpa=-150
expect 2 "allowed: one of 'one_sided', 'two_sided'" -- run apple --set wall.contraction_mode=sideways
expect 2 "--checkpoint-every = 1234" -- run apple --checkpoint-every 1234
expect 2 "no such checkpoint" -- run apple --restart "$tmp/none.ckpt"
expect 2 "--states: 'abc'" -- series apple --states 1,abc
expect 2 "damped contracted wall" -- run carrot --set numerics.time_step_s=1e-9
expect 2 "unknown command 'sereis'; allowed: run, series, paper" -- sereis apple
# the environment's choice of force-kernel instruction set (core/isa.hpp)
CELLDRY_ISA=sse9 expect 2 "CELLDRY_ISA=sse9: unknown instruction set; allowed: auto, baseline, avx2, avx512" -- run apple
# in a file: the file, the key, the value and what is allowed
printf '[cell]\nname = "x"\nradius_um = "big"\n' > "$tmp/type.toml"
expect 2 "type.toml:3: cell.radius_um has the wrong type" -- run "$tmp/type.toml"
sed 's/^turgor_kpa/turgr_kpa/' "$(dirname "$0")/../presets/apple.toml" > "$tmp/typo.toml"
expect 2 "typo.toml:12: unknown key 'cell.turgr_kpa'" -- run "$tmp/typo.toml"
printf '[cell\nradius_um = 5\n' > "$tmp/syntax.toml"
expect 2 "syntax.toml:1:" -- run "$tmp/syntax.toml"
sed '/^radius_um/d' "$(dirname "$0")/../presets/apple.toml" > "$tmp/missing.toml"
expect 2 "required key 'cell.radius_um' is missing" -- run "$tmp/missing.toml"
if [ -e "$tmp/out/summary.json" ]; then echo "FAIL: a refused run wrote summary.json"; fail=1; fi
"$exe" schema | grep -q "cell.radius_um" || { echo "FAIL: schema lacks cell.radius_um"; fail=1; }
out=$("$exe" check apple 2>&1) || { echo "FAIL: check apple: $out"; fail=1; }
for want in "sound speed" "damped contracted wall" "wall particle" "estimated memory" "3082 fluid"; do
  grep -q "$want" <<<"$out" || { echo "FAIL: check apple lacks '$want': $out"; fail=1; }
done
grep -q "steady.method = relaxation" <<<"$out" || { echo "FAIL: check apple does not use the relaxation method by default"; fail=1; }
out=$("$exe" check apple --paper-faithful 2>&1) || { echo "FAIL: check apple --paper-faithful: $out"; fail=1; }
grep -q "time step 1e-09 s (numerics.time_step_s, steady.method = dynamic)" <<<"$out" ||
  { echo "FAIL: --paper-faithful does not select the dynamic method at the paper's step: $out"; fail=1; }
expect 2 "steady.method" -- run apple --set steady.method=fast
expect 2 "relaxation.time_step_safety" -- run apple --set relaxation.time_step_safety=1.5
# a system too large for the machine: check counts it without building it, run refuses it
huge=(--set cell.n_fluid=100000000 --set cell.n_wall=100000000)
out=$("$exe" check apple "${huge[@]}" 2>&1) || { echo "FAIL: check of a huge apple: $out"; fail=1; }
for want in "100000000 fluid + 100000000 wall (299999994 bonds" "not built" "too large for this machine"; do
  grep -q "$want" <<<"$out" || { echo "FAIL: check of a huge apple lacks '$want': $out"; fail=1; }
done
expect 2 "needs about .* GB of memory" -- run apple "${huge[@]}"
expect 2 "--no-memory-check" -- series apple "${huge[@]}"
# the studies: bad levels, keys, steps, data files and bounds, before anything runs
expect 2 "--levels: 'fine' is not allowed" -- convergence apple --levels coarse,fine
expect 2 "1 distinct level" -- convergence apple --levels paper,2067
expect 2 "'cell.radius' is not a configuration key" -- sensitivity apple --keys cell.radius
expect 2 "'cell.n_wall' is not a real-valued key" -- sensitivity apple --keys cell.n_wall
expect 2 "--step = 0.7 is not allowed" -- sensitivity apple --step 0.7
expect 2 "cannot open" -- calibrate apple --data "$tmp/none.csv" --fit cell.contraction_a
printf 'x_over_x0,diameter_ratio\n0.5,0.9\n0.1,big\n' > "$tmp/bad.csv"
expect 2 "bad.csv:3: column 2 diameter_ratio = 'big' is not a number" -- calibrate apple --data "$tmp/bad.csv" --fit cell.contraction_a
printf 'x_over_x0,diameter\n0.1,0.9\n' > "$tmp/col.csv"
expect 2 "col.csv:1: column 2 'diameter' is not known" -- calibrate apple --data "$tmp/col.csv" --fit cell.contraction_a
printf 'x_over_x0,diameter_ratio\n1.2,0.9\n' > "$tmp/x.csv"
expect 2 "x.csv:2: column 1 x_over_x0 = 1.2 is not allowed" -- calibrate apple --data "$tmp/x.csv" --fit cell.contraction_a
printf 'diameter_ratio\n0.9\n' > "$tmp/nox.csv"
expect 2 "nox.csv:1: no column x_over_x0" -- calibrate apple --data "$tmp/nox.csv" --fit cell.contraction_a
printf 'x_over_x0,diameter_ratio\n0.1,0.9\n' > "$tmp/ok.csv"
expect 2 "'cell.contraction' is not a configuration key" -- calibrate apple --data "$tmp/ok.csv" --fit cell.contraction
expect 2 "'cell.name' is not a real-valued key" -- calibrate apple --data "$tmp/ok.csv" --fit cell.name
expect 2 "excludes the start value 0.2" -- calibrate apple --data "$tmp/ok.csv" --fit cell.contraction_a --bounds cell.contraction_a=0.3:0.4
# tissue
expect 2 "--cells = '2,2' is not allowed; allowed: three whole numbers" -- tissue apple --cells 2,2
expect 2 "--cells = '2,x,2' is not allowed" -- tissue apple --cells 2,x,2
expect 2 "tissue.cells_x" -- tissue apple --cells 0,2,2
expect 2 "tissue.lattice" -- tissue apple --set tissue.lattice=square
expect 2 "tissue.lamella_breaking_strain" -- tissue apple --set tissue.lamella_breaking_strain=-1
expect 2 "tissue.lattice = hexagonal is not allowed with tissue.geometry = voronoi" -- tissue apple --geometry voronoi --lattice hexagonal
expect 2 "tissue.porosity = 0.3 is not allowed with tissue.geometry = spheres" -- tissue apple --geometry spheres --set tissue.porosity=0.3
expect 2 "tissue.lattice = hexagonal is not allowed with tissue.geometry = voronoi" -- tissue apple --lattice hexagonal
expect 2 "tissue.radius_cv = 0.2 is not allowed with tissue.seeds = jittered_lattice" -- tissue apple --set tissue.radius_cv=0.2
expect 2 "tissue.jitter = 0.5 is not allowed" -- tissue apple --geometry voronoi --set tissue.jitter=0.5
expect 2 "tissue.porosity = 0.05 is not allowed here (coarse resolution, 2x2x2 cells" -- tissue apple --geometry voronoi --resolution coarse --set tissue.porosity=0.05
expect 2 "--geometry" -- tissue apple --geometry cubes
expect 2 "tissue.radius_cv = 0.5 is not allowed for a 1x1x30 block" -- tissue apple --cells 1,1,30 --resolution coarse --set tissue.seeds=random_packing --set tissue.radius_cv=0.5
# compression
expect 2 "compression.drainage" -- compress apple --drainage sideways
expect 2 "compression.strain = 1.5" -- compress apple --strain 1.5
expect 2 "compression.steps = 0" -- compress apple --steps 0
expect 2 "--lattice needs --cells" -- compress apple --lattice cubic
expect 2 "--geometry needs --cells" -- compress apple --geometry voronoi
expect 2 "moisture" -- compress apple --moisture 0
expect 2 "compression.plate_stiffness_ratio = 1e+06" -- compress apple --set compression.plate_stiffness_ratio=1e6
expect 2 "compression.drainage = drained is not allowed with procedure.drying = water_loss" -- compress apple --drainage drained --moisture 0.5 --set procedure.drying=water_loss --set fluid.density_method=summation
expect 2 "compression.drainage = timed is not allowed with procedure.drying = water_loss" -- compress apple --hold-s 60 --moisture 0.5 --set procedure.drying=water_loss --set fluid.density_method=summation
expect 2 "procedure.fluid_repack_iterations = 300 is not allowed" -- run apple --set procedure.fluid_repack_iterations=300
expect 2 "steady.method = relaxation (the fluid is packed again" -- series apple --consistent-fluid --paper-faithful
expect 2 "compression.speed_m_per_s = 1e-06 is not allowed with compression.drainage = undrained" -- compress apple --speed-m-per-s 1e-6 --drainage undrained
expect 2 "compression.hold_s = 60 is not allowed with compression.drainage = drained" -- compress apple --hold-s 60 --drainage drained
expect 2 "compression.drainage = timed is not allowed with compression.speed_m_per_s = 0" -- compress apple --drainage timed
expect 2 "compression.speed_m_per_s = -1" -- compress apple --speed-m-per-s -1
expect 2 "compression.permeability_m_per_pa_s = 0" -- compress apple --hold-s 60 --set compression.permeability_m_per_pa_s=0
expect 2 "compression.hold_s" -- compress apple --hold-s soon
expect 2 "compression.drainage = undrained is not allowed with coupling.turgor_load = fluid_particles" -- compress apple --set coupling.turgor_load=fluid_particles
[ -e "$tmp/out" ] && { echo "FAIL: a refused study wrote $tmp/out"; fail=1; }
[ $fail -eq 0 ] && echo "cli_errors: all refusals as expected"
exit $fail
