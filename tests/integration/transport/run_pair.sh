#!/usr/bin/env bash
# run_pair.sh PROBE VENDOR_A VENDOR_B — two probe processes exchange every message type.
set -u
probe=$1; a=$2; b=$3
domain=$(( (RANDOM % 50) + 100 ))
"$probe" --dds "$a" --name alice --peer bob --domain "$domain" --timeout 25 & pa=$!
"$probe" --dds "$b" --name bob --peer alice --domain "$domain" --timeout 25 & pb=$!
wait $pa; ra=$?
wait $pb; rb=$?
echo "alice($a) exit $ra, bob($b) exit $rb"
[ $ra -eq 0 ] && [ $rb -eq 0 ]
