#!/usr/bin/env bash
# A shared libuvc exports exactly the functions uvc.h marks UVC_API: nothing internal leaks (the
# build hides it), nothing public is missing. Usage: exports.sh LIBRARY HEADER
set -eu
lib=$1
header=$2
want=$(grep -v '^#' "$header" | grep -o 'UVC_API [^(]*(' | sed -E 's/.*[^A-Za-z0-9_]([A-Za-z0-9_]+)\($/\1/' | sort -u)
# the linker's own symbols are not the library's
have=$(nm -D --defined-only "$lib" | awk '{ print $NF }' | grep -v -x -E '_init|_fini|_edata|_end|__bss_start' | sort -u)
[ -n "$want" ] || { echo "no UVC_API function found in $header"; exit 1; }
# every function the header declares is marked (an unmarked one would be hidden, and missing from a shared build)
unmarked=$(grep -E '^[A-Za-z_][A-Za-z0-9_ *]*[ *]uvc_[a-z0-9_]+\(' "$header" | grep -v '^UVC_API ' || true)
[ -z "$unmarked" ] || { echo "declared in $header without UVC_API:"; echo "$unmarked"; exit 1; }
if [ "$want" != "$have" ]; then
  echo "exported symbols of $lib differ from the UVC_API functions of $header (< header only, > library only):"
  diff <(echo "$want") <(echo "$have") || true
  exit 1
fi
echo "$(echo "$have" | wc -l) exported symbols, all of them UVC_API functions of uvc.h"
