#!/usr/bin/env bash
# Runs every cargo-fuzz target of fuzz/ for N seconds each (default 30) and exits non-zero
# when a target crashes (panic, invariant violation, sanitizer report, timeout).
#   scripts/fuzz.sh [N]            all targets
#   TARGETS="element_eval" scripts/fuzz.sh 60
# The libFuzzer seed is fixed (FUZZ_SEED, default 1) so that a CI run explores the same
# inputs every time; set FUZZ_SEED=0 for a random one.
# Installs cargo-fuzz if missing. On a stable toolchain RUSTC_BOOTSTRAP=1 lets cargo-fuzz
# pass its -Z flags (AddressSanitizer, sanitizer coverage). New corpus entries go to a
# temporary directory: the committed seed corpus (fuzz/corpus/TARGET) stays small.
# Crash inputs are kept in fuzz/artifacts/TARGET/.
set -euo pipefail

N="${1:-30}"
TARGETS="${TARGETS:-element_eval preset_inverse gain_scheduler controller_step}"
cd "$(dirname "$0")/../fuzz"

if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "cargo-fuzz not found: installing it from crates.io"
    cargo install cargo-fuzz --locked
fi
if ! rustc --version | grep -q nightly; then
    export RUSTC_BOOTSTRAP=1
fi

status=0
for t in $TARGETS; do
    mkdir -p "corpus/$t"
    work="$(mktemp -d)"
    echo "=== fuzzing $t for ${N} s"
    if cargo fuzz run "$t" "$work" "corpus/$t" -- -max_total_time="$N" -seed="${FUZZ_SEED:-1}" -timeout=10 -print_final_stats=1; then
        echo "=== $t: no crash"
    else
        echo "=== $t: CRASH (see fuzz/artifacts/$t/)"
        status=1
    fi
    rm -rf "$work"
done
exit "$status"
