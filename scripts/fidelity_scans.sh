#!/usr/bin/env bash
# The six shared scans the fidelity scripts measure (sourced by scripts/fidelity_results.sh and
# scripts/ray_end_sweep.sh, so both score the same models): one row per scan,
#   name | file in the shared data folder | read flags | iso | TF | precompute flags
# Surfaces above ~84k vertices are simplified to the paper's mesh size (its chest had 83,949).
# shellcheck disable=SC2034  # used by the scripts that source this file
FIDELITY_SCANS=(
  "stent|stent_128x128x256_uint8.raw.gz||16.5|ct-soft-tissue|--target-vertices 84000"
  "chest|lidc2chest_256x256x133_uint8.raw.gz|--spacing 1.40625,1.40625,2.5|59.5|ct-soft-tissue|--target-vertices 84000"
  "kiwi|kiwi_128x128x128_uint8.raw|--spacing 0.46875,0.46875,0.5|40.5|mri|--target-vertices 84000"
  "tooth|tooth_103x94x161_uint8.raw||100.5|ct-bone|"
  "headsq|headsq_64x64x93_int16.raw|--spacing 3.2,3.2,1.5|644.5|ct-bone|"
  "colin27|colin27_ch2_181x217x181_uint8.nii.gz||40.5|mri|--target-vertices 84000"
)
