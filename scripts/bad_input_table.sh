#!/usr/bin/env bash
# Regenerates the table "Bad inputs and faults, run" of docs/robustness.md: every defect of
# issue #14 (and a few more bad inputs) made again in a scratch folder, the command run with a
# 20 s limit, and one markdown row per case: what was given, the command, the exit status, the
# first line vos printed, and whether anything was left behind. A case that crashes (exit >= 128),
# hangs (the limit) or prints more than one line fails the script.
#
#   scripts/bad_input_table.sh [--vos build/vos]         (needs ../shared/data for two cases)
set -uo pipefail
vos=$(realpath build/vos)
[[ ${1:-} == --vos ]] && vos=$(realpath "$2")
data=$(realpath "${VOS_SHARED_DATA:-$(dirname "$0")/../../shared/data}" 2> /dev/null || echo /nonexistent)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
status=0

# row "what was given" COMMAND...: runs the command, prints one table row.
row() {
  local what=$1
  shift
  local before after
  before=$(find . -newer "$work/.stamp" -type f 2> /dev/null | sort)
  timeout 20 "$@" > out.txt 2> err.txt
  local rc=$?
  after=$(find . -newer "$work/.stamp" -type f ! -name out.txt ! -name err.txt 2> /dev/null | sort)
  local lines first
  lines=$(wc -l < err.txt)
  first=$(head -1 err.txt | sed "s|$work/||g; s/|/\\\\|/g")
  first=${first//$data/\$D}
  local verdict="ok"
  if ((rc >= 124)); then verdict="**CRASH/HANG (exit $rc)**"; status=1; fi
  if ((rc != 0 && lines != 1)); then verdict="**$lines lines**"; status=1; fi
  local cmd="$*"
  cmd=${cmd//$vos/vos}
  cmd=${cmd//$work\//}
  cmd=${cmd//$data/\$D}
  printf '| %s | `%s` | %s | %s | %s |\n' "$what" "$cmd" "$rc" "${first:-(nothing)}" "$verdict"
  : "$before$after"
}

"$vos" --quiet precompute phantom:spheres:32 --iso 150 --cones 2 --lines 4 --sampling paper -o m.vos
cp m.vos m.orig
touch .stamp
echo "| input / fault | command | exit | first line of stderr | verdict |"
echo "|---|---|---|---|---|"

# 1. deeply nested JSON in a TF field
python3 -c "print('[{\"Name\":\"x\",\"RGBPoints\":[0,0,0,0,1,1,1,1],\"vosOpacityMode\":' + '['*100000 + ']'*100000 + '}]')" > deep.json
row "TF JSON nested 100,000 deep in vosOpacityMode" "$vos" render m.vos --tf deep.json -o deep.png
# 2. FIFO as the input volume / model
mkfifo fifo.nrrd fifo.vos
row "a FIFO as the volume" "$vos" info fifo.nrrd
row "a FIFO as the model" "$vos" render fifo.vos -o f.png
# 3. NRRD line skip over a 20 MB file without newlines
head -c 20000000 /dev/zero > big.raw
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 10 10 10\nencoding: raw\nline skip: 5\ndata file: big.raw\n' > skip.nhdr
row "NRRD \`line skip: 5\` into a 20 MB file with no newline" "$vos" info skip.nhdr
# 5. control bytes in a header
printf 'NRRD0004\ntype: \033[31mred\007\r\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n' > esc.nrrd
row "NRRD header with ESC, BEL, CR in a field" "$vos" info esc.nrrd
# 6. NIfTI scale factor that overflows
python3 - << 'EOF'
import struct
h = bytearray(348)
struct.pack_into('<i', h, 0, 348)
struct.pack_into('<8h', h, 40, 3, 2, 2, 2, 1, 1, 1, 1)
struct.pack_into('<hh', h, 70, 4, 16)           # datatype int16, bitpix
struct.pack_into('<8f', h, 76, 1, 1, 1, 1, 1, 1, 1, 1)
struct.pack_into('<f', h, 108, 352.0)          # vox_offset
struct.pack_into('<ff', h, 112, 3e38, 0.0)     # scl_slope, scl_inter
h[344:348] = b'n+1\0'
open('slope.nii', 'wb').write(bytes(h) + b'\0' * 4 + struct.pack('<8h', *range(1000, 1008)))
EOF
row "NIfTI with scl_slope 3e38 (slope × stored overflows float)" "$vos" info slope.nii
# 7. CLI errors
row "a bad flag value" "$vos" precompute phantom:spheres:32 --iso 150 --cones -3 -o bad.vos
row "an unknown flag" "$vos" render m.vos --frobnicate -o t.png
row "--threads -1" "$vos" --threads -1 info m.vos
row "--termination nan" "$vos" recolor m.vos --tf ct-bone --termination nan
# 8. partial effect on failure
row "recolor with --save-tf into a missing folder" "$vos" recolor m.vos --tf ct-bone --save-tf missing/dir/tf.json
cmp -s m.vos m.orig && echo "| (after the row above) | \`cmp m.vos m.orig\` | 0 | the model is unchanged | ok |" ||
  { echo "| (after the row above) | \`cmp m.vos m.orig\` | 1 | **the model changed** | **partial effect** |"; status=1; }
# 10. output that is a directory
mkdir outdir.ply
row "an output that is a folder" "$vos" surface phantom:spheres:32 --iso 150 -o outdir.ply
# 11. trailing garbage, NUL in JSON, data file outside the header's folder
printf '[{"Name":"x","RGBPoints":[0,0,0,0,1,1,1,1]}]\0garbage' > nul.json
row "TF JSON followed by NUL and garbage" "$vos" render m.vos --tf nul.json -o n.png
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: /etc/hostname\n' > abs.nhdr
row "detached NRRD whose data file is /etc/hostname" "$vos" info abs.nhdr
if [[ -f $data/ctchest_64x64x64_uint8.raw ]]; then
  gzip -c "$data/ctchest_64x64x64_uint8.raw" > c_64x64x64_uint8.raw.gz
  printf 'trailing' >> c_64x64x64_uint8.raw.gz
  row "gzip stream followed by garbage" "$vos" info c_64x64x64_uint8.raw.gz
fi
# 12. a model with valid checksums but NaN contents is covered by ModelValidation tests (it
# needs a model writer); here: a truncated and a byte-flipped model.
head -c 300 m.orig > trunc.vos
row "a model cut to 300 bytes" "$vos" render trunc.vos -o t.png
cp m.orig flip.vos && printf '\xff' | dd of=flip.vos bs=1 seek=2000 conv=notrunc status=none
row "a model with one byte flipped" "$vos" render flip.vos -o t.png
# Resource limits
[[ -f $data/stent_128x128x256_int16.raw.gz ]] &&
  row "an 8 MiB volume with --max-memory 1M" "$vos" --max-memory 1M info "$data/stent_128x128x256_int16.raw.gz"
printf 'NRRD0004\ntype: uint16\ndimension: 3\nsizes: 100000 100000 100000\nencoding: raw\n\n' > huge.nrrd
row "NRRD header claiming 2 PB of voxels" "$vos" info huge.nrrd
# DICOM (issue #12 / fuzz_dicom)
if [[ -d $data/dicom/ct_head_phantom_philips_5mm ]]; then
  mkdir dcm && cp "$data"/dicom/ct_head_phantom_philips_5mm/I1* dcm/ && chmod u+w dcm/*
  f=$(ls dcm | head -1)
  head -c 700 "dcm/$f" > cut && mv cut "dcm/$f"
  row "DICOM series with one slice cut to 700 bytes" "$vos" info dcm
  rm -rf dcm
fi
printf '%128s' '' > junk.dcm && printf 'DICM\x02\x00\x00\x00UL\x04\x00\xff\xff\xff\x7f' >> junk.dcm
row "DICOM whose meta group length runs past the file" "$vos" info junk.dcm
exit $status
