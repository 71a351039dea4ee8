#!/bin/bash
# CTest fixture "slurm" for tests/batch_slurm: starts a single-node cluster
# (scripts/slurm-local) in DIR before the test and stops it after, so a bare
# `ctest` needs no cluster started by hand.
#
#   slurm_fixture.sh start DIR   # writes DIR/slurm_conf (the SLURM_CONF to
#                                # use) or DIR/unavailable (why not)
#   slurm_fixture.sh stop DIR
#
# A cluster that cannot start (not root, packages missing) is not a failure
# of this fixture: the reason goes to DIR/unavailable, and the test reports
# itself skipped with it, unless ENTO3D_REQUIRE_SLURM=1 (scripts/test) makes
# it fail. A SLURM_CONF already in the environment is used as it is.
set -u
action=${1:?usage: slurm_fixture.sh start|stop DIR}
dir=${2:?usage: slurm_fixture.sh start|stop DIR}
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$dir"
case "$action" in
  start)
    rm -f "$dir/slurm_conf" "$dir/unavailable" "$dir/started"
    if [ -n "${SLURM_CONF:-}" ]; then
      echo "$SLURM_CONF" >"$dir/slurm_conf"
      echo "slurm fixture: using the cluster of SLURM_CONF=$SLURM_CONF"
      exit 0
    fi
    if out=$("$root/scripts/slurm-local" start "$dir/cluster" 2>&1); then
      conf=$(sed -n 's/^export SLURM_CONF=//p' <<<"$out")
      echo "$conf" >"$dir/slurm_conf"
      touch "$dir/started"
      echo "slurm fixture: started a single-node cluster ($conf)"
    else
      echo "scripts/slurm-local could not start Slurm: ${out##*$'\n'}" \
        >"$dir/unavailable"
      cat "$dir/unavailable"
    fi
    exit 0
    ;;
  stop)
    if [ -f "$dir/started" ]; then
      "$root/scripts/slurm-local" stop "$dir/cluster"
      rm -f "$dir/started"
    fi
    exit 0
    ;;
  *) echo "slurm_fixture.sh: unknown action '$action'" >&2; exit 2 ;;
esac
