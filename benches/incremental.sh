#!/usr/bin/env bash
# How long a user's crate takes to rebuild after an edit of its robot YAML (targets: < 2 s for the
# 4-DOF in debug; < 2 s for the 64-link arm in release).
#
#   benches/incremental.sh [ROBOT_YAML] [--release]
#   benches/incremental.sh benches/robots/64dof.yaml --release
#
# ROBOT_YAML defaults to robots/4dof.yaml (relative to the workspace root). The script creates a
# throwaway binary crate in /tmp that depends on flatarm by path with `default-features = false`
# and expands `flat_robot!("robot.yaml")` on a copy of the robot, builds it once (cold, not part
# of the target), then times with the same cargo:
#   - a no-op rebuild;
#   - `touch robot.yaml` (same content) and rebuild;
#   - EDITS times: change the first passive joint's damping, rebuild, run the binary and check that
#     it prints the new value (so the macro really was expanded again).
# It prints every time (and the peak memory of the build, where /usr/bin/time is installed) and
# the median of the edits. EDITS=5 by default; KEEP=1 keeps the crate; CARGO_TARGET_DIR is
# ignored (the crate has its own target/). The inputs of the crate's calls are opaque
# (`black_box`), as a real controller's are, so that the optimiser cannot fold the robot away.
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
robot="robots/4dof.yaml"
profile_flag=()
profile_dir="debug"
for a in "$@"; do
    case "$a" in
        --release) profile_flag=(--release); profile_dir="release" ;;
        -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
        *) robot="$a" ;;
    esac
done
edits="${EDITS:-5}"
cargo="${CARGO:-cargo}"
unset CARGO_TARGET_DIR CARGO_BUILD_TARGET_DIR

work="$(mktemp -d /tmp/flatarm-incremental.XXXXXX)"
cleanup() { if [[ "${KEEP:-0}" != 1 ]]; then rm -rf "$work"; else echo "kept $work"; fi; }
trap cleanup EXIT

mkdir -p "$work/src"
# The robot under a fixed name, so that the type is always `IncrementalArm`.
sed 's/^name:.*/name: incremental_arm/' "$root/$robot" > "$work/robot.yaml"
grep -q 'damping:' "$work/robot.yaml" || { echo "error: $robot has no damping field to edit" >&2; exit 1; }
original="$(grep -o 'damping: *[^ ,}]*' "$work/robot.yaml" | head -n1 | sed 's/damping: *//')"

cat > "$work/Cargo.toml" <<EOF
[package]
name = "flatarm-incremental"
version = "0.0.0"
edition = "2024"
publish = false

[dependencies]
flatarm = { path = "$root", default-features = false }

[workspace]
EOF
# The workspace's versions of the dependencies (cargo drops what this crate does not use).
cp "$root/Cargo.lock" "$work/Cargo.lock"

# Uses every function a controller would (inherent and through the trait), so that all of them
# are compiled, not only what one call needs.
cat > "$work/src/main.rs" <<'EOF'
use flatarm::FlatRobot;

flatarm::flat_robot!("robot.yaml");

fn main() {
    use std::hint::black_box;
    const N: usize = IncrementalArm::DOF;
    let q = black_box([0.1; N]);
    let qd = black_box([0.2; N]);
    let y1 = black_box([0.3; 6]);
    let proximal = black_box([[0.1, 0.2, 0.3]; IncrementalArm::MOTORS - 1]);
    let m = IncrementalArm::mass_matrix(&q);
    let b = IncrementalArm::coriolis(&q, &qd);
    let g = IncrementalArm::gravity(&q);
    let tau = IncrementalArm::motor_torques_first_order(&y1, &proximal);
    let tau0 = IncrementalArm::motor_torques_frictionless(&black_box([0.3; 5]), &proximal);
    let joints = IncrementalArm::joints_from_flat_first_order(&y1, &proximal);
    let robot: &dyn FlatRobot = &IncrementalArm;
    let mut flat_m = [0.0; N * N];
    robot.mass_matrix(&q, &mut flat_m);
    let tip = robot.tip(&q);
    println!("dof {N}");
    println!("damping {:e}", IncrementalArm::PASSIVE_JOINTS[0].damping);
    println!("{} {} {} {} {} {} {} {:?}", m[0][0], b[0], g[0], tau[0], tau0[0], joints[0][0], flat_m[0], tip);
}
EOF

now() { date +%s.%N; }
timer=()
if [[ -x /usr/bin/time ]]; then timer=(/usr/bin/time -f %M -o "$work/rss"); fi
build() {
    local t0 t1 rss=""
    t0="$(now)"
    (cd "$work" && "${timer[@]}" "$cargo" build -q "${profile_flag[@]}")
    t1="$(now)"
    if [[ -s "$work/rss" ]]; then rss="$(tail -n1 "$work/rss" | awk '{printf ", %.0f MB", $1 / 1024}')"; fi
    echo "$t0 $t1" | awk -v rss="$rss" '{printf "%.3f s%s", $2 - $1, rss}'
}
run() { "$work/target/$profile_dir/flatarm-incremental"; }

echo "robot: $robot, profile: $profile_dir, crate: $work"
echo "cargo: $("$cargo" --version), load: $(cut -d' ' -f1-3 /proc/loadavg)"
cold="$(build)"
echo "cold build (flatarm, flatarm-macros, flatarm-codegen and their dependencies): ${cold}; $(run | sed -n 's/^dof /n = /p')"
noop="$(build)"
echo "no-op rebuild: ${noop}"
touch "$work/robot.yaml"
touched="$(build)"
echo "touch robot.yaml, rebuild: ${touched}"

times=()
for i in $(seq 1 "$edits"); do
    if (( i % 2 )); then value="2.5e-5"; else value="$original"; fi
    sed -i "0,/damping: *[^ ,}]*/s//damping: $value/" "$work/robot.yaml"
    t="$(build)"
    printed="$(run | sed -n 's/^damping //p')"
    # Compare as numbers: the binary prints e.g. 2.5e-5 as 2.5e-5 and 1.87e-5 as 1.87e-5.
    if ! awk -v a="$printed" -v b="$value" 'BEGIN { exit !(a + 0 == b + 0) }'; then
        echo "error: after the edit the binary prints damping $printed, expected $value" >&2
        exit 1
    fi
    echo "edit $i (damping -> $value), rebuild: ${t} (binary prints damping $printed)"
    times+=("${t%% s*}")
done
median="$(printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}')"
echo "median rebuild after a YAML edit: ${median} s (target < 2 s)"
