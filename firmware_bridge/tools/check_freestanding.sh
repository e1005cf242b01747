#!/usr/bin/env bash
# Fails if the device-side core library references the heap, exceptions, RTTI or OS calls.
#   check_freestanding.sh <libfb_core.a>
set -euo pipefail
lib=${1:?usage: check_freestanding.sh <static library>}
undef=$(nm -C -u "$lib" | awk '{print $2}' | sort -u)
bad=$(grep -E '^(malloc|calloc|realloc|free|operator new|operator delete|__cxa_throw|__cxa_allocate_exception|__cxa_begin_catch|__gxx_personality|typeinfo|vtable for __cxxabiv1|pthread_|clock_gettime|clock_nanosleep|time|gettimeofday|syscall|open|close|read|write|ioctl|socket|printf|fprintf|puts|abort|exit|std::)' <<<"$undef" || true)
if [[ -n "$bad" ]]; then
  echo "check_freestanding: $lib references:" >&2
  echo "$bad" >&2
  exit 1
fi
echo "check_freestanding: $lib is free of heap, exceptions, RTTI and OS calls; it needs only:"
echo "${undef:-(nothing)}" | sed 's/^/  /'
