#!/usr/bin/env bash
# CTest test (built with -DVOS_WITH_MPI=ON): `mpirun -np 2 vos precompute` writes a model
# byte-identical to the single-process one (paper and profile sampling), leaves no part files behind, and a failure on
# the ranks (an iso value with no surface) ends every rank with exit status 1 and one
# "vos: ..." line, writing nothing.
#   mpi_precompute_test.sh MPIRUN VOS
set -euo pipefail
mpirun=$1
vos=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# As root (CI containers) Open MPI refuses to start without these; --oversubscribe: the
# test must pass on a 1-core machine too.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
run_mpi() { "$mpirun" --oversubscribe -np 2 "$@"; }
common=(precompute phantom:fruit --sampling paper --iso 60.5 --cones 4 --lines 4 --coarse 2000)

"$vos" --quiet --threads 2 "${common[@]}" -o "$dir/single.vos" > "$dir/single.txt"
run_mpi "$vos" --verbose --threads 1 "${common[@]}" -o "$dir/mpi.vos" > "$dir/mpi.txt"  # --verbose: the timing table names the ranks
cmp "$dir/single.vos" "$dir/mpi.vos"
grep -q "rank 0 of 2 MPI ranks" "$dir/mpi.txt"
if ls "$dir" | grep -q part; then echo "part files left behind"; ls "$dir"; exit 1; fi
# More ranks than some blocks need: still identical.
run_mpi "$vos" --quiet --threads 1 "${common[@]}" -o "$dir/mpi2.vos" > /dev/null
cmp "$dir/single.vos" "$dir/mpi2.vos"

# A failure on every rank: status 1, a vos: message, no output, no parts.
set +e
run_mpi "$vos" --quiet precompute phantom:fruit --sampling paper --iso 5000.5 -o "$dir/none.vos" > "$dir/fail.txt" 2>&1
status=$?
set -e
if [[ $status -eq 0 ]]; then echo "a failing run exited 0"; cat "$dir/fail.txt"; exit 1; fi
grep -q "^vos: " "$dir/fail.txt"
if [[ -e "$dir/none.vos" ]] || ls "$dir" | grep -q part; then echo "output or parts left"; ls "$dir"; exit 1; fi
# Profile sampling (the default) over ranks, with a coarse level: the same bytes as one process.
profile=(precompute phantom:fruit --iso 60.5 --cones 3 --lines 4 --coarse 2000)
"$vos" --quiet --threads 2 "${profile[@]}" -o "$dir/psingle.vos" > /dev/null
run_mpi "$vos" --quiet --threads 1 "${profile[@]}" -o "$dir/pmpi.vos" > /dev/null
cmp "$dir/psingle.vos" "$dir/pmpi.vos"
"$vos" info "$dir/pmpi.vos" > "$dir/pinfo.txt"  # (not piped into grep -q: pipefail and SIGPIPE)
grep -q "^sampling *profile" "$dir/pinfo.txt"
if ls "$dir" | grep -q part; then echo "part files left behind"; ls "$dir"; exit 1; fi
echo "mpi precompute: byte-identical to one process; failures end every rank"
