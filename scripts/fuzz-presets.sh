#!/usr/bin/env bash
# Fuzzes the preset parser and validator (tests/fuzz/preset_fuzzer.cpp) with libFuzzer under
# AddressSanitizer and UBSan, then merges the inputs that reach new code into the kept corpus,
# tests/fuzz/corpus/presets, which ctest replays (fuzz_corpus_tests). Needs clang and
# libclang-rt-14-dev (scripts/install-deps.sh --fuzz). A crash is saved in build-fuzz/crashes/
# and the script fails; replay one with build-fuzz/preset_fuzzer FILE.
#
#   scripts/fuzz-presets.sh [SECONDS]      default 600
set -euo pipefail
seconds=${1:-600}
cd "$(dirname "$0")/.."
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz >/dev/null

# The dictionary: every key, section and choice docs/PRESETS.md names, and TOML's own tokens.
dict=build-fuzz/presets.dict
{
    grep -o '`[a-z_][a-z0-9_]*`' docs/PRESETS.md | tr -d '`'
    grep -o '`\[\[\?[a-z_.]*\]\]\?`' docs/PRESETS.md | tr -d '`'
    grep -o '`"[a-z0-9_]*"`' docs/PRESETS.md | tr -d '`"'
    printf '%s\n' '[' ']' '[[' ']]' '{' '}' '=' ',' '.' '"' "'" '"""' true false nan inf -inf +inf 1e308 \
        -0.0 0x7fffffffffffffff 9223372036854775807 '#set ' '[0]' '[1]' 'bounds' 'shape'
} | sort -u | sed 's/\\/\\\\/g; s/"/\\"/g; s/.*/"&"/' >"$dict"

work=build-fuzz/preset-corpus
mkdir -p "$work" build-fuzz/crashes
./build-fuzz/preset_fuzzer "$work" tests/fuzz/corpus/presets -dict="$dict" -max_len=4096 -timeout=10 \
    -rss_limit_mb=4096 -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix=build-fuzz/crashes/
# Keep only what reaches code the kept corpus does not.
./build-fuzz/preset_fuzzer -merge=1 tests/fuzz/corpus/presets "$work" 2>&1 | grep -E 'MERGE-OUTER: [0-9]+ new files' || true
