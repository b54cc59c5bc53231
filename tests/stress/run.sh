#!/usr/bin/env bash
# Builds and runs the C stress test against the release cdylib.
#   tests/stress/run.sh [threads] [per_thread] [cnn|classical]     plain run (RSS figures)
#   tests/stress/run.sh --valgrind [threads] [per_thread] [...]    under memcheck (leaks)
#   tests/stress/run.sh --helgrind [threads] [per_thread] [...]    under helgrind (races)
set -euo pipefail
cd "$(dirname "$0")/../.."
tool=""
case "${1:-}" in --valgrind) tool=memcheck; shift ;; --helgrind) tool=helgrind; shift ;; esac
lib=target/release
[ -f "$lib/libenvlight.so" ] || cargo build --release -p envlight --lib
mkdir -p target/stress
cc -std=c11 -O2 -g -Wall -Wextra -Werror -D_GNU_SOURCE -Iinclude tests/stress/stress.c \
   -L"$lib" -lenvlight -Wl,-rpath,"$PWD/$lib" -lpthread -lm -o target/stress/stress
[ -n "$tool" ] && export ENVLIGHT_STRESS_UNDER_VALGRIND=1
case "$tool" in
  memcheck) exec valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite --suppressions=tests/c/valgrind.supp \
              --show-leak-kinds=definite target/stress/stress "$@" ;;
  helgrind) exec valgrind -q --tool=helgrind --error-exitcode=1 target/stress/stress "$@" ;;
  *) exec target/stress/stress "$@" ;;
esac
