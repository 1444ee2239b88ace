// Tests of the PARM record: where the volume came from (source_path, raw and read options) and the
// optional intensity fields (source_unit, source_p_low/high).
#include "vos/model/model_record.h"

#include <cmath>

#include <gtest/gtest.h>

#include "vos/core/error.h"
#include "vos/model/describe_model.h"
#include "vos/model/model_file.h"

namespace vos {
namespace {

VosModel with_source() {
  VosModel m;
  m.params.iso = 100.5;
  m.source_name = "scan.bin";
  m.source_hash = 0xABCDEF0123456789ull;
  m.source_dims = glm::ivec3(20, 30, 40);
  m.source_spacing = glm::dvec3(0.5, 0.5, 1.25);
  m.source_path = "/data/scans/my scan\\with\nodd name.bin";
  m.source_type = "int16";
  m.source_raw.dims = glm::ivec3(20, 30, 40);
  m.source_raw.type = VoxelType::Int16;
  m.source_raw.spacing = glm::dvec3(0.5, 0.5, 1.25);
  m.source_raw.big_endian = true;
  m.source_raw.header_bytes = 352;
  return m;
}

TEST(ModelRecord, WhereTheVolumeCameFromRoundTrips) {
  const VosModel m = with_source();
  VosModel back;
  read_model_record(model_record(m), kModelFormatVersion, "m.vos", back);
  EXPECT_EQ(back.source_path, m.source_path);
  EXPECT_EQ(back.source_type, "int16");
  ASSERT_TRUE(back.source_raw.dims && back.source_raw.type && back.source_raw.spacing);
  EXPECT_EQ(*back.source_raw.dims, glm::ivec3(20, 30, 40));
  EXPECT_EQ(*back.source_raw.type, VoxelType::Int16);
  EXPECT_EQ(*back.source_raw.spacing, glm::dvec3(0.5, 0.5, 1.25));
  EXPECT_TRUE(back.source_raw.big_endian);
  EXPECT_EQ(back.source_raw.header_bytes, 352u);
  EXPECT_NE(describe_model(back).find("read with --dims 20,30,40 --type int16 --spacing 0.5,0.5,1.25 --big-endian "
                                      "--header-bytes 352"),
            std::string::npos)
      << describe_model(back);
}

// The read options a cropped DICOM series was read with come back, so the volume reads again
// to the same content hash.
TEST(ModelRecord, ReadOptionsRoundTrip) {
  VosModel m = with_source();
  m.source_crop = "10:20,:,-5:5mm";
  m.source_series = "1.2.840.113619.2.55\nx";  // escaped like every name
  m.source_resample = false;
  m.source_any_data_file = true;
  VosModel back;
  read_model_record(model_record(m), kModelFormatVersion, "m.vos", back);
  EXPECT_EQ(back.source_crop, m.source_crop);
  EXPECT_EQ(back.source_series, m.source_series);
  EXPECT_FALSE(back.source_resample);
  EXPECT_TRUE(back.source_any_data_file);
  EXPECT_NE(describe_model(back).find("--crop 10:20,:,-5:5mm --series 1.2.840.113619.2.55"), std::string::npos)
      << describe_model(back);
  VosModel plain;
  read_model_record(model_record(with_source()), kModelFormatVersion, "m.vos", plain);
  EXPECT_EQ(plain.source_crop, "");
  EXPECT_TRUE(plain.source_resample);
  EXPECT_FALSE(plain.source_any_data_file);
}

// Version-2 records written before these keys existed (and version 1) have none of them.
TEST(ModelRecord, RecordsWithoutTheSourceKeysStillRead) {
  VosModel m = with_source();
  m.source_path.clear();
  m.source_type.clear();
  m.source_raw = RawOptions{};
  const std::string text = model_record(m);
  EXPECT_EQ(text.find("source_path"), std::string::npos);
  EXPECT_EQ(text.find("source_raw"), std::string::npos);
  VosModel back = with_source();
  read_model_record(text, kModelFormatVersion, "old.vos", back);
  EXPECT_EQ(back.source_path, "");
  EXPECT_FALSE(back.source_raw.dims.has_value());
  EXPECT_FALSE(back.source_raw.big_endian);
}

// Version ≤ 3 models had no normals key: their normals were central differences. From
// version 4 the key is required like every other parameter, and round-trips.
// Version ≤ 4 models had no profile_noise key: every ray was fitted at the tolerance. From
// version 5 the key is required like every other parameter, and round-trips.
TEST(ModelRecord, ProfileNoiseKeyIsZeroBeforeVersion5) {
  VosModel m = with_source();
  m.params.profile_noise = 2.5;
  std::string text = model_record(m);
  {
    VosModel back;
    read_model_record(text, kModelFormatVersion, "m.vos", back);
    EXPECT_EQ(back.params.profile_noise, 2.5);
  }
  const std::size_t a = text.find("profile_noise=2.5\n");
  ASSERT_NE(a, std::string::npos) << text;
  text.erase(a, std::string("profile_noise=2.5\n").size());
  VosModel back;
  read_model_record(text, 4, "old.vos", back);
  EXPECT_EQ(back.params.profile_noise, 0.0);
  try {
    read_model_record(text, 5, "new.vos", back);
    ADD_FAILURE() << "a version-5 record without profile_noise was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("profile_noise"), std::string::npos) << e.what();
  }
}

// Version ≤ 5 models had no profile_hu_span key: the tolerance was a fraction of the whole
// range. From version 6 the key is required, and round-trips.
TEST(ModelRecord, ProfileHuSpanKeyIsOffBeforeVersion6) {
  VosModel m = with_source();
  EXPECT_TRUE(m.params.profile_hu_span);  // the default
  m.params.profile_hu_span = false;
  {
    VosModel back;
    read_model_record(model_record(m), kModelFormatVersion, "m.vos", back);
    EXPECT_FALSE(back.params.profile_hu_span);
  }
  m.params.profile_hu_span = true;
  std::string text = model_record(m);
  const std::size_t a = text.find("profile_hu_span=true\n");
  ASSERT_NE(a, std::string::npos) << text;
  text.erase(a, std::string("profile_hu_span=true\n").size());
  VosModel back;
  read_model_record(text, 5, "old.vos", back);
  EXPECT_FALSE(back.params.profile_hu_span);
  try {
    read_model_record(text, 6, "new.vos", back);
    ADD_FAILURE() << "a version-6 record without profile_hu_span was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("profile_hu_span"), std::string::npos) << e.what();
  }
}

TEST(ModelRecord, NormalsKeyIsCentralBeforeVersion4) {
  VosModel m = with_source();
  m.params.normals = NormalGradient::Central;
  std::string text = model_record(m);
  {
    VosModel back;
    read_model_record(text, kModelFormatVersion, "m.vos", back);
    EXPECT_EQ(back.params.normals, NormalGradient::Central);
  }
  m.params.normals = NormalGradient::Sobel;
  text = model_record(m);
  const std::size_t a = text.find("normals=sobel\n");
  ASSERT_NE(a, std::string::npos) << text;
  text.erase(a, std::string("normals=sobel\n").size());
  VosModel back;
  read_model_record(text, 3, "old.vos", back);
  EXPECT_EQ(back.params.normals, NormalGradient::Central);
  try {
    read_model_record(text, 4, "new.vos", back);
    ADD_FAILURE() << "a version-4 record without normals was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("normals"), std::string::npos) << e.what();
  }
}

TEST(ModelRecord, BadSourceValuesNameTheKey) {
  const std::string good = model_record(with_source());
  for (const auto& [key, bad] : std::vector<std::pair<std::string, std::string>>{{"source_raw_dims", "20 0 40"},
                                                                                 {"source_raw_dims", "20 30"},
                                                                                 {"source_raw_type", "complex128"},
                                                                                 {"source_raw_spacing", "0.5 -1 1"},
                                                                                 {"source_raw_big_endian", "maybe"},
                                                                                 {"source_raw_header_bytes", "-3"},
                                                                                 // Out of int range (fuzz_params found
                                                                                 // the int conversion undefined).
                                                                                 {"source_dims", "4.1e113 2 2"},
                                                                                 {"source_dims", "2 2.5 2"},
                                                                                 {"source_raw_dims", "2 2 3e9"}}) {
    std::string text = good;
    const std::size_t a = text.find(key + "=");
    ASSERT_NE(a, std::string::npos) << key;
    const std::size_t b = text.find('\n', a);
    text.replace(a, b - a, key + "=" + bad);
    VosModel back;
    try {
      read_model_record(text, kModelFormatVersion, "m.vos", back);
      ADD_FAILURE() << key << "=" << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

TEST(ModelRecord, UnitAndPercentilesRoundTripAndAreOptional) {
  VosModel m;
  m.source_name = "head";
  m.source_min = -1024;
  m.source_max = 782;
  m.source_unit = std::string("HU");  // not = "HU": a GCC 12 -Wmaybe-uninitialized false positive
  m.source_p_low = -1000.5;
  m.source_p_high = 412.25;
  const std::string rec = model_record(m);
  EXPECT_NE(rec.find("source_unit=HU\n"), std::string::npos);
  VosModel back;
  read_model_record(rec, 2, "m.vos", back);
  EXPECT_EQ(back.source_unit, "HU");
  EXPECT_EQ(back.source_p_low, -1000.5);
  EXPECT_EQ(back.source_p_high, 412.25);
  // Unknown values are not written, and a record without them (version 1, early version 2)
  // reads as "unit unknown, no percentiles".
  VosModel plain;
  const std::string old = model_record(plain);
  EXPECT_EQ(old.find("source_unit"), std::string::npos);
  EXPECT_EQ(old.find("source_p_low"), std::string::npos);
  VosModel o;
  o.source_unit = "stale";
  read_model_record(old, 2, "old.vos", o);
  EXPECT_TRUE(o.source_unit.empty());
  EXPECT_TRUE(std::isnan(o.source_p_low));
  EXPECT_TRUE(std::isnan(o.source_p_high));
  // Nonsense percentiles are refused by name.
  std::string bad = rec;
  bad.replace(bad.find("source_p_high=412.25"), std::string("source_p_high=412.25").size(), "source_p_high=-2000");
  try {
    read_model_record(bad, 2, "bad.vos", o);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("source_p_high"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vos
