#include "vos/io/orientation.h"

#include <array>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/io/io_test_util.h"
#include "vos/io/read_volume.h"

namespace vos {
namespace {

using testing::Bytes;
using testing::temp_dir;

TEST(Orientation, CodesAndNearestAxes) {
  const glm::dmat3 ras(1.0);
  EXPECT_EQ(io::orientation_code(ras, io::kRasSpace), "RAS");
  EXPECT_EQ(io::orientation_code(ras, io::kLpsSpace), "LPS");
  glm::dmat3 m(glm::dvec3(0, -1, 0), glm::dvec3(0, 0, 2), glm::dvec3(-3, 0, 0));
  EXPECT_EQ(io::orientation_code(m, io::kLpsSpace), "ASR");
  const io::AxisMap map = io::nearest_lps(m);
  // Output x takes grid axis k (reversed), y takes i (reversed), z takes j.
  EXPECT_EQ(map.from, (std::array<int, 3>{2, 0, 1}));
  EXPECT_EQ(map.flip, (std::array<bool, 3>{true, true, false}));
  EXPECT_EQ(io::describe_axis_map(map), "axes permuted (i,j,k -> y,z,x), flipped x, y");
  EXPECT_DOUBLE_EQ(io::residual_angle_deg(m, map), 0.0);
  EXPECT_TRUE(io::nearest_lps(glm::dmat3(1.0)).identity());
  EXPECT_EQ(io::describe_axis_map(io::nearest_lps(glm::dmat3(1.0))), "none");
  // 10 degrees about z: still the identity map, with the angle reported.
  const double a = 10.0 * 3.14159265358979323846 / 180.0;
  const glm::dmat3 r(glm::dvec3(std::cos(a), std::sin(a), 0), glm::dvec3(-std::sin(a), std::cos(a), 0),
                     glm::dvec3(0, 0, 1));
  EXPECT_TRUE(io::nearest_lps(r).identity());
  EXPECT_NEAR(io::residual_angle_deg(r, io::nearest_lps(r)), 10.0, 1e-9);
  // RAS -> LPS negates x and y.
  glm::dmat3 d(1.0);
  ASSERT_TRUE(io::to_lps(io::kRasSpace, d));
  EXPECT_EQ(io::orientation_code(d, io::kLpsSpace), "RAS");
  glm::dmat3 x(1.0);
  EXPECT_FALSE(io::to_lps(io::kXyzSpace, x));
}

// The anatomy: an LPS grid whose every voxel is distinct, so any wrong flip or permutation shows.
struct Truth {
  glm::ivec3 dims{5, 4, 3};
  glm::dvec3 spacing{0.5, 0.75, 2.0};
  glm::dvec3 origin{-10, 20, 30};  // LPS
  std::uint16_t value(glm::ivec3 t) const { return std::uint16_t(t.x + 7 * t.y + 37 * t.z + 1); }
};

// One of the 48 ways to store it: stored axis c runs along LPS axis perm[c], sign[c].
struct Storage {
  std::array<int, 3> perm;
  std::array<int, 3> sign;
};

struct Stored {
  glm::ivec3 dims;
  glm::dvec3 spacing;
  glm::dmat3 dirs;    // LPS unit directions of the stored axes
  glm::dvec3 origin;  // LPS position of stored voxel (0,0,0)
  std::vector<std::uint16_t> voxels;
};

Stored store(const Truth& t, const Storage& s) {
  Stored out;
  glm::ivec3 first;  // truth index of stored (0,0,0)
  for (int c = 0; c < 3; ++c) {
    const int a = s.perm[std::size_t(c)];
    out.dims[c] = t.dims[a];
    out.spacing[c] = t.spacing[a];
    out.dirs[c] = glm::dvec3(0.0);
    out.dirs[c][a] = s.sign[std::size_t(c)];
    first[a] = s.sign[std::size_t(c)] > 0 ? 0 : t.dims[a] - 1;
  }
  out.origin = t.origin + glm::dvec3(first) * t.spacing;
  out.voxels.resize(std::size_t(out.dims.x * out.dims.y * out.dims.z));
  for (int k = 0; k < out.dims.z; ++k)
    for (int j = 0; j < out.dims.y; ++j)
      for (int i = 0; i < out.dims.x; ++i) {
        const int idx[3] = {i, j, k};
        glm::ivec3 ti;
        for (int c = 0; c < 3; ++c) {
          const int a = s.perm[std::size_t(c)];
          ti[a] = s.sign[std::size_t(c)] > 0 ? idx[c] : t.dims[a] - 1 - idx[c];
        }
        out.voxels[std::size_t(i + out.dims.x * (j + out.dims.y * k))] = t.value(ti);
      }
  return out;
}

std::vector<Storage> all_storages() {
  std::vector<Storage> out;
  const std::array<std::array<int, 3>, 6> perms = {{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (const auto& p : perms)
    for (int m = 0; m < 8; ++m) out.push_back({p, {m & 1 ? -1 : 1, m & 2 ? -1 : 1, m & 4 ? -1 : 1}});
  return out;
}

void write_nifti(const std::string& path, const Stored& s) {
  testing::NiftiSpec n;
  n.dim = {s.dims.x, s.dims.y, s.dims.z};
  n.datatype = 512;  // uint16
  n.bitpix = 16;
  n.sform_code = 1;
  for (int c = 0; c < 3; ++c) n.pixdim[c + 1] = s.spacing[c];
  // NIfTI's world is RAS: negate x and y of directions and origin.
  const glm::dvec3 flip(-1, -1, 1);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) n.srow[r][c] = flip[r] * s.dirs[c][r] * s.spacing[c];
    n.srow[r][3] = flip[r] * s.origin[r];
  }
  testing::write_file(path, testing::concat(testing::nifti_header(n), testing::pack(s.voxels, false)));
}

std::string vec(glm::dvec3 v) {
  char b[128];
  std::snprintf(b, sizeof b, "(%.17g,%.17g,%.17g)", v.x, v.y, v.z);
  return b;
}

void write_nrrd(const std::string& path, const Stored& s, bool ras) {
  const glm::dvec3 f = ras ? glm::dvec3(-1, -1, 1) : glm::dvec3(1.0);
  // Built by appending (GCC 12's -Wrestrict misfires on "literal" + std::to_string()).
  std::string h = "NRRD0004\ntype: ushort\ndimension: 3\nsizes: ";
  h += std::to_string(s.dims.x) + " " + std::to_string(s.dims.y) + " " + std::to_string(s.dims.z);
  h += "\nencoding: raw\nendian: little\nspace: ";
  h += ras ? "right-anterior-superior" : "left-posterior-superior";
  h += "\nspace directions:";
  for (int c = 0; c < 3; ++c) {
    h += ' ';
    h += vec(f * s.dirs[c] * s.spacing[c]);
  }
  h += "\nspace origin: ";
  h += vec(f * s.origin);
  h += "\n\n";
  testing::write_file(path, testing::concat(testing::to_bytes(h), testing::pack(s.voxels, false)));
}

void write_mha(const std::string& path, const Stored& s) {
  char b[512];
  std::string h = "ObjectType = Image\nNDims = 3\nDimSize = ";
  h += std::to_string(s.dims.x) + " " + std::to_string(s.dims.y) + " " + std::to_string(s.dims.z);
  h += "\nElementType = MET_USHORT\nTransformMatrix =";
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      h += ' ';
      h += std::to_string(int(s.dirs[c][r]));
    }
  std::snprintf(b, sizeof b,
                "\nOffset = %.17g %.17g %.17g\nElementSpacing = %.17g %.17g %.17g\nElementDataFile = LOCAL\n",
                s.origin.x, s.origin.y, s.origin.z, s.spacing.x, s.spacing.y, s.spacing.z);
  h += b;
  testing::write_file(path, testing::concat(testing::to_bytes(h), testing::pack(s.voxels, false)));
}

void expect_truth(const Volume& v, const Truth& t, const std::string& what) {
  ASSERT_EQ(v.dims(), t.dims) << what;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(v.spacing()[i], t.spacing[i], 1e-9) << what;
    EXPECT_NEAR(v.origin()[i], t.origin[i], 1e-6) << what;
  }
  for (int z = 0; z < t.dims.z; ++z)
    for (int y = 0; y < t.dims.y; ++y)
      for (int x = 0; x < t.dims.x; ++x)
        ASSERT_EQ(v.value(x, y, z), t.value({x, y, z})) << what << " at " << x << "," << y << "," << z;
}

// The same anatomy stored in all 48 axis orders and directions, in three formats (NRRD in
// both LPS and RAS space) loads as the same LPS volume: voxels, spacing and origin.
TEST(Orientation, EveryStorageOrderLoadsAsTheSameLpsVolume) {
  const auto dir = temp_dir();
  const Truth t;
  int n = 0;
  for (const Storage& s : all_storages()) {
    const Stored st = store(t, s);
    const std::string tag = std::to_string(n++);
    const std::string nii = (dir / ("a" + tag + ".nii")).string(), nrrd = (dir / ("a" + tag + ".nrrd")).string(),
                      nrrd_ras = (dir / ("r" + tag + ".nrrd")).string(), mha = (dir / ("a" + tag + ".mha")).string();
    write_nifti(nii, st);
    write_nrrd(nrrd, st, false);
    write_nrrd(nrrd_ras, st, true);
    write_mha(mha, st);
    for (const std::string& p : {nii, nrrd, nrrd_ras, mha}) {
      ReadInfo info;
      const Volume v = read_volume(p, ReadOptions{}, &info);
      expect_truth(v, t, p + " (" + info.orientation + ", " + info.orientation_applied + ")");
      EXPECT_EQ(info.oblique_deg, 0.0) << p;
    }
  }
}

TEST(Orientation, ObliqueScansUseTheNearestAxesAndReportTheRest) {
  const auto dir = temp_dir();
  const Truth t;
  Stored st = store(t, {{1, 0, 2}, {-1, 1, 1}});  // i along -y, j along +x: "AL S"
  // Turn the stored axes 12 degrees about z.
  const double a = 12.0 * 3.14159265358979323846 / 180.0;
  const glm::dmat3 rot(glm::dvec3(std::cos(a), std::sin(a), 0), glm::dvec3(-std::sin(a), std::cos(a), 0),
                       glm::dvec3(0, 0, 1));
  const glm::dvec3 origin = st.origin;
  st.dirs = rot * st.dirs;
  const auto p = (dir / "oblique.nii").string();
  write_nifti(p, st);
  ReadInfo info;
  const Volume v = read_volume(p, ReadOptions{}, &info);
  EXPECT_NEAR(info.oblique_deg, 12.0, 1e-3);
  EXPECT_NE(v.orientation_note.find("rotation of 12.00 degrees is not applied"), std::string::npos)
      << v.orientation_note;
  ASSERT_EQ(v.dims(), t.dims);
  for (int z = 0; z < t.dims.z; ++z)
    for (int y = 0; y < t.dims.y; ++y)
      for (int x = 0; x < t.dims.x; ++x) ASSERT_EQ(v.value(x, y, z), t.value({x, y, z}));
  // The origin is the exact position of the new first voxel: the stored far end of axis i
  // (which runs along -y, turned by 12 degrees, and is flipped).
  const glm::dvec3 want = origin + rot * glm::dvec3(0, -1, 0) * (double(st.dims.x - 1) * st.spacing.x);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(v.origin()[i], want[i], 1e-4);
}

TEST(Orientation, VolumesWithoutOrientationAreLeftAlone) {
  const auto dir = temp_dir();
  const auto p = (dir / "plain_2x2x2_uint8.raw").string();
  testing::write_file(p, Bytes{1, 2, 3, 4, 5, 6, 7, 8});
  ReadInfo info;
  const Volume v = read_volume(p, ReadOptions{}, &info);
  EXPECT_EQ(v.value(1, 0, 0), 2);
  EXPECT_EQ(info.orientation, "");
  EXPECT_NE(info.orientation_applied.find("no orientation stated"), std::string::npos);
  // NRRD in scanner-xyz space: directions without anatomy are not applied.
  const auto n = (dir / "xyz.nrrd").string();
  testing::write_file(n, testing::concat(testing::to_bytes("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\n"
                                                           "encoding: raw\nspace: scanner-xyz\n"
                                                           "space directions: (-1,0,0) (0,1,0) (0,0,1)\n\n"),
                                         Bytes{1, 2, 3, 4, 5, 6, 7, 8}));
  ReadInfo ninfo;
  const Volume w = read_volume(n, ReadOptions{}, &ninfo);
  EXPECT_EQ(w.value(1, 0, 0), 2);
  EXPECT_NE(ninfo.orientation_applied.find("no orientation stated"), std::string::npos);
}

// The shared colin27 head (NIfTI, sform RAS) rewritten at test time with its axes permuted
// and flipped — a sagittal-first "SPL"-like storage — loads voxel for voxel like the original.
TEST(SharedData, Colin27InAnotherStorageOrderLoadsIdentically) {
  VOS_REQUIRE_SHARED_DATA(colin, "colin27_ch2_181x217x181_uint8.nii.gz");
  ReadInfo oinfo;
  const Volume a = read_volume(colin, ReadOptions{}, &oinfo);
  EXPECT_EQ(oinfo.orientation, "RAS");
  EXPECT_EQ(oinfo.orientation_applied, "flipped x, y to LPS");
  ASSERT_EQ(a.dims(), glm::ivec3(181, 217, 181));
  // Store LPS volume `a` with stored axes: i = +z (S), j = -y (A), k = -x (R).
  const glm::ivec3 d = a.dims();
  const glm::ivec3 sd(d.z, d.y, d.x);
  std::vector<std::uint8_t> vox(a.voxel_count());
  for (int k = 0; k < sd.z; ++k)
    for (int j = 0; j < sd.y; ++j)
      for (int i = 0; i < sd.x; ++i)
        vox[std::size_t(i + sd.x * (j + sd.y * k))] = a.data<std::uint8_t>()[a.index(d.x - 1 - k, d.y - 1 - j, i)];
  const glm::dvec3 first = a.world_position(glm::dvec3(d.x - 1, d.y - 1, 0));  // LPS
  testing::NiftiSpec n;
  n.dim = {sd.x, sd.y, sd.z};
  n.sform_code = 1;
  // RAS columns: i = +S, j = A (= -P), k = R (= -L): in RAS (0,0,1), (0,1,0), (1,0,0).
  n.srow[0][0] = 0, n.srow[0][1] = 0, n.srow[0][2] = 1, n.srow[0][3] = -first.x;
  n.srow[1][0] = 0, n.srow[1][1] = 1, n.srow[1][2] = 0, n.srow[1][3] = -first.y;
  n.srow[2][0] = 1, n.srow[2][1] = 0, n.srow[2][2] = 0, n.srow[2][3] = first.z;
  const auto dir = temp_dir();
  const auto p = (dir / "colin_sar.nii").string();
  testing::write_file(p, testing::concat(testing::nifti_header(n), testing::pack(vox, false)));
  ReadInfo info;
  const Volume b = read_volume(p, ReadOptions{}, &info);
  EXPECT_EQ(info.orientation, "SAR");
  ASSERT_EQ(b.dims(), a.dims());
  EXPECT_EQ(std::memcmp(a.bytes().data(), b.bytes().data(), a.byte_size()), 0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(b.origin()[i], a.origin()[i], 1e-4);
}

}  // namespace
}  // namespace vos
