#!/usr/bin/env bash
# Regenerates datasets-gen/sha256.txt with the qs CLI and sha256sum (an implementation
# independent of the test's OpenSSL one). Run only when the generators' output changes
# on purpose, and bump qs::gen::kGeneratorVersion with it.
#   datasets-gen/make_sha256.sh build/bin/qs > datasets-gen/sha256.txt
set -euo pipefail
QS=${1:?usage: make_sha256.sh path/to/qs}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "# SHA-256 of generated volumes (raw bytes): family scale-or-WxHxD seed type sha256"
echo "# $("$QS" --version), generator $(grep -o 'qsgen-[0-9]*' "$(dirname "$0")/include/qs/gen/generate.h")"
entry() {  # family size seed type
  local size=(--scale "$2")
  [[ $2 == *x*x* ]] && size=(--dims ${2//x/ })
  "$QS" gen "$1" "$tmp/v.raw" "${size[@]}" --seed "$3" --type "$4" >/dev/null
  echo "$1 $2 $3 $4 $(sha256sum "$tmp/v.raw" | cut -d' ' -f1)"
}
for f in $("$QS" gen --list | awk 'NR > 1 { print $1 }'); do
  if [ "$f" = strata ]; then entry "$f" 0.25 1 u8; else entry "$f" 0.125 1 u8; fi
done
entry strata 0.25 7 u16
entry terrain1 37x29x23 1 u8
entry terrain2 0.1 4 u8
entry battery 0.125 3 u32
entry wing 0.0625 5 u16
entry magnetic 0.125 2 u8
entry many-runs 0.0625 9 u8
