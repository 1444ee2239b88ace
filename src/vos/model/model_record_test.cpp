// Tests of the PARM record's optional intensity fields (source_unit, source_p_low/high).
#include "vos/model/model_record.h"

#include <cmath>

#include <gtest/gtest.h>

#include "vos/core/error.h"

namespace vos {
namespace {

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
