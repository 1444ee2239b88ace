#pragma once
// The PARM record of a .vos model: what the model was made from and how, as UTF-8
// "key=value" lines — the source (source_name, source_hash, source_dims, source_spacing,
// source_min, source_max, and when known source_unit, source_p_low, source_p_high; then, when
// known, where to read the volume again: source_path, source_type and the raw read options
// source_raw_dims, source_raw_type, source_raw_spacing, source_raw_big_endian,
// source_raw_header_bytes, and the read options source_crop, source_series,
// source_no_resample, source_any_data_file) followed by write_record() of the
// pre-visualization parameter table (model/precompute_params.h). Text, so `vos info` can print
// it as stored. The optional keys were added within format version 2 (unreleased); files
// without them (version 1, early version 2) load with the unit unknown, no percentiles and no
// recorded path.
// Values round-trip exactly (numbers in shortest round-trip form; names escape '\\', '\n'
// and '\r').
#include <cstdint>
#include <string>
#include <string_view>

#include "vos/model/vos_model.h"

namespace vos {

std::string model_record(const VosModel& model);

// Fills the source fields and params of `model` from a record written by `format_version`
// (1: threshold/percentile stored as _lo/_hi pairs). Throws vos::Error "<what>: parameter
// '<key>' ..." for a missing key or a value that does not parse.
void read_model_record(std::string_view text, std::uint32_t format_version, const std::string& what, VosModel& model);

}  // namespace vos
