#!/bin/sh
# A campaign split over MPI ranks (rank 0 keeps the database, two ranks run
# trials; with 2 ranks, one) ends with the same results as one process running every trial.
# Usage: mpi_equals_one_process.sh FTSIM MPIRUN CONFIG SCRATCH_DIR [RANKS]
set -eu
ftsim=$1 mpirun=$2 config=$3 dir=$4 ranks=${5:-2}
rm -rf "$dir" && mkdir -p "$dir"
"$ftsim" campaign --config "$config" --set campaign.jobs=1 --db "$dir/one.sqlite" \
  --out-dir "$dir/one" --log-level warn >/dev/null
# --oversubscribe: more ranks than cores; --allow-run-as-root: CI containers.
OMPI_MCA_btl_vader_single_copy_mechanism=none \
  "$mpirun" --oversubscribe --allow-run-as-root -n "$ranks" \
  "$ftsim" campaign --config "$config" --db "$dir/mpi.sqlite" --out-dir "$dir/mpi" \
  --log-level warn >/dev/null
"$ftsim" campaign results --db "$dir/one.sqlite" > "$dir/one.txt"
"$ftsim" campaign results --db "$dir/mpi.sqlite" > "$dir/mpi.txt"
test -s "$dir/one.txt"
diff "$dir/one.txt" "$dir/mpi.txt"
echo "mpi_equals_one_process: $(grep -c '^trial' "$dir/one.txt") trials equal"
