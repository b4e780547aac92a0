#!/usr/bin/env bash
# A write interrupted by a signal leaves no temporary file and dies of the signal.
#   signal_cleanup.sh QS DIR SIGNAL EXPECTED_STATUS
# Starts `qs gen` (which streams a raw volume into its temporary file), waits until the
# temporary file exists, sends SIGNAL, and checks the exit status (128 + signal), that no
# `.OUT.tmp.*` file is left and that no output appeared.
set -u
qs=$1 dir=$2 sig=$3 want=$4
rm -rf "$dir" && mkdir -p "$dir"
out="$dir/sig.raw"
set -m  # job control: a background job gets SIGINT's default action, not "ignored"
"$qs" gen strata "$out" --dims 1024 1024 512 >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 400); do
  compgen -G "$dir/.sig.raw.tmp.*" >/dev/null && break
  sleep 0.025
done
if ! compgen -G "$dir/.sig.raw.tmp.*" >/dev/null; then
  kill -KILL "$pid" 2>/dev/null
  echo "no temporary file appeared"
  exit 1
fi
kill "-$sig" "$pid"
wait "$pid"
rc=$?
left=$(ls -A "$dir")
if [ "$rc" != "$want" ]; then echo "exit status $rc, expected $want"; exit 1; fi
if [ -n "$left" ]; then echo "left behind: $left"; exit 1; fi
echo "SIG$sig: exit status $rc, nothing left in $dir"
