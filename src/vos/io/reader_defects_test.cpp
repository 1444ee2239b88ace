// Regression tests for the reader defects of issue #14 (each failed before its fix):
//   #2 a FIFO (or any non-regular file) as volume, detached data file or model never hangs;
//   #3 NRRD `line skip` reads blocks, not one byte per read();
//   #6 values that overflow after scaling are refused;
//   #11 trailing gzip garbage, attached NRRD data longer than its sizes, detached data files
//       outside the header's folder, NRRD `data file: LIST`, messages that name the file;
//   item 4: a volume larger than the memory limit is refused before allocating.
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "test_data.h"
#include "vos/io/io_test_util.h"
#include "vos/io/read_volume.h"

namespace vos {
namespace {

namespace fs = std::filesystem;
using testing::Bytes;
using testing::temp_dir;

// Runs f on a thread and fails (instead of hanging the suite) if it takes more than 5 s.
template <class F> void within_5s(F&& f) {
  std::atomic<bool> done{false};
  std::thread t([&] {
    f();
    done = true;
  });
  for (int i = 0; i < 500 && !done; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!done) {
    ADD_FAILURE() << "blocked for more than 5 s";
    t.detach();  // the process exits with the failure; nothing else can be done with a blocked open()
    std::_Exit(1);
  }
  t.join();
}

TEST(ReaderDefects, FifoInputsAreRefusedWithoutBlocking) {
  const auto dir = temp_dir();
  const auto fifo = (dir / "pipe_2x2x2_uint8.raw").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  within_5s([&] { VOS_EXPECT_ERROR(read_volume(fifo), fifo, "is a FIFO (named pipe), not a regular file"); });
  for (const char* name : {"p.nii", "p.nrrd", "p.mha"}) {
    const auto f = (dir / name).string();
    ASSERT_EQ(::mkfifo(f.c_str(), 0600), 0);
    within_5s([&] { VOS_EXPECT_ERROR(read_volume(f), f, "is a FIFO"); });
  }
  // Detached data files that are FIFOs.
  const auto data = (dir / "data.raw").string();
  ASSERT_EQ(::mkfifo(data.c_str(), 0600), 0);
  const auto nhdr = (dir / "x.nhdr").string();
  testing::write_text(nhdr, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: data.raw\n");
  within_5s([&] { VOS_EXPECT_ERROR(read_volume(nhdr), nhdr, "data file: " + data + ": is a FIFO"); });
  const auto mhd = (dir / "x.mhd").string();
  testing::write_text(mhd, "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = data.raw\n");
  within_5s([&] { VOS_EXPECT_ERROR(read_volume(mhd), mhd, "ElementDataFile: " + data + ": is a FIFO"); });
}

TEST(ReaderDefects, NrrdLineSkipReadsInBlocks) {
  // A 130-byte header pointing at 20 MB without a newline: one byte per read() took over a
  // minute to find that the line skip runs past the end; 64 KiB blocks take milliseconds.
  const auto dir = temp_dir();
  testing::write_text(dir / "d.dat", std::string(std::size_t(20) << 20, 'x'));
  const auto nh = (dir / "x.nhdr").string();
  testing::write_text(nh,
                      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nline skip: 1\n"
                      "data file: d.dat\n");
  const auto t0 = std::chrono::steady_clock::now();
  VOS_EXPECT_ERROR(read_volume(nh), nh, "line skip 1 runs past the end");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
  // The lines counted are the right ones: the data starts right after the third newline,
  // also when the newlines straddle a 64 KiB block boundary.
  testing::write_text(dir / "e.dat", "l1\nl2\nl3\nABCDEFGH");
  testing::write_text(nh,
                      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nline skip: 3\n"
                      "data file: e.dat\n");
  EXPECT_EQ(read_volume(nh).value(0, 0, 0), 'A');
  EXPECT_EQ(read_volume(nh).value(1, 1, 1), 'H');
  std::string far(65535, 'y');
  far += "\n\n";
  far += "12345678";
  testing::write_text(dir / "e.dat", far);
  testing::write_text(nh,
                      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nline skip: 2\n"
                      "data file: e.dat\n");
  EXPECT_EQ(read_volume(nh).value(0, 0, 0), '1');
}

TEST(ReaderDefects, ValuesThatOverflowAfterScalingAreRefused) {
  const auto dir = temp_dir();
  testing::NiftiSpec s;
  s.version = 2;
  s.dim = {2, 2, 2};
  s.datatype = 4;  // int16
  s.bitpix = 16;
  s.scl_slope = 1e308;  // finite, but times 1000 it is not
  const auto p = (dir / "huge.nii").string();
  testing::write_file(
      p, testing::concat(testing::nifti_header(s), testing::pack(std::vector<std::int16_t>(8, 1000), false)));
  VOS_EXPECT_ERROR(read_volume(p), p, "not finite in float arithmetic");
  s.scl_slope = 1e36;  // finite in double, beyond float range
  testing::write_file(
      p, testing::concat(testing::nifti_header(s), testing::pack(std::vector<std::int16_t>(8, 1000), false)));
  VOS_EXPECT_ERROR(read_volume(p), p, "not finite in float arithmetic");
}

TEST(ReaderDefects, TrailingGzipGarbageIsRefusedZeroPaddingIsNot) {
  const auto dir = temp_dir();
  const Bytes voxels(8, 7);
  const auto p = (dir / "v_2x2x2_uint8.raw.gz").string();
  testing::write_file(p, testing::concat(testing::gzip_bytes(voxels), testing::to_bytes("GARBAGE!")));
  VOS_EXPECT_ERROR(read_volume(p), p, "8 bytes of trailing garbage after the end of the compressed stream");
  testing::write_file(p, testing::concat(testing::gzip_bytes(voxels), Bytes(512, 0)));
  EXPECT_EQ(read_volume(p).value(1, 1, 1), 7);
  // Two members (cat a.gz b.gz) are still one stream.
  testing::write_file(p, testing::concat(testing::gzip_bytes(Bytes(4, 7)), testing::gzip_bytes(Bytes(4, 7))));
  EXPECT_EQ(read_volume(p).value(1, 1, 1), 7);
  // NIfTI .nii.gz too.
  testing::NiftiSpec s;
  const auto n = (dir / "a.nii.gz").string();
  testing::write_file(n, testing::concat(testing::gzip_bytes(testing::concat(testing::nifti_header(s), voxels)),
                                         testing::to_bytes("xx")));
  VOS_EXPECT_ERROR(read_volume(n), n, "trailing garbage");
}

TEST(ReaderDefects, NrrdDataLongerThanItsSizesIsRefused) {
  const auto dir = temp_dir();
  const auto p = (dir / "a.nrrd").string();
  const std::string h = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n";
  testing::write_file(p, testing::concat(testing::to_bytes(h), Bytes(9, 1)));
  VOS_EXPECT_ERROR(read_volume(p), p,
                   "size mismatch: 2x2x2 uint8 voxels need 8 bytes, the attached data has 9 (1 more)");
  testing::write_file(p, testing::concat(testing::to_bytes(h), Bytes(8, 1)));
  EXPECT_EQ(read_volume(p).value(1, 1, 1), 1);
  // gzip: decompressed bytes beyond the sizes.
  const std::string hz = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n";
  testing::write_file(p, testing::concat(testing::to_bytes(hz), testing::gzip_bytes(Bytes(10, 1))));
  VOS_EXPECT_ERROR(read_volume(p), p, "the decompressed data has 2 more");
}

TEST(ReaderDefects, DetachedDataMustStayInTheHeadersFolder) {
  const auto dir = temp_dir();
  fs::create_directories(dir / "sub");
  testing::write_file(dir / "sub" / "d.raw", Bytes(8, 3));
  testing::write_file(dir / "outside.raw", Bytes(8, 4));
  fs::create_directories(dir / "hdr");
  const auto nh = (dir / "hdr" / "x.nhdr").string();
  auto nrrd = [](const std::string& file) {
    return "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: " + file + "\n";
  };
  // Absolute paths, ".." and symbolic links leading out are refused ...
  testing::write_text(nh, nrrd((dir / "outside.raw").string()));
  VOS_EXPECT_ERROR(read_volume(nh), nh, "is an absolute path (detached data must lie in the header's folder");
  testing::write_text(nh, nrrd("../outside.raw"));
  VOS_EXPECT_ERROR(read_volume(nh), nh, "'../outside.raw' leaves the header's folder");
  fs::create_symlink(dir / "outside.raw", dir / "hdr" / "link.raw");
  testing::write_text(nh, nrrd("link.raw"));
  VOS_EXPECT_ERROR(read_volume(nh), nh, "outside the header's folder");
  const auto mhd = (dir / "hdr" / "x.mhd").string();
  testing::write_text(mhd, "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = /etc/passwd\n");
  VOS_EXPECT_ERROR(read_volume(mhd), mhd, "ElementDataFile: '/etc/passwd' is an absolute path");
  // ... unless allowed.
  ReadOptions any;
  any.data_files = DataFilePolicy::Anywhere;
  testing::write_text(nh, nrrd("../outside.raw"));
  EXPECT_EQ(read_volume(nh, any).value(0, 0, 0), 4);
  // Inside the folder (and below it) is fine, "a/../b" too.
  const auto top = (dir / "x.nhdr").string();
  testing::write_text(top, nrrd("sub/../sub/d.raw"));
  EXPECT_EQ(read_volume(top).value(0, 0, 0), 3);
}

TEST(ReaderDefects, MessagesNameTheFile) {
  const auto dir = temp_dir();
  const auto nh = (dir / "list.nhdr").string();
  testing::write_text(nh,
                      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: LIST\n"
                      "a.raw\nb.raw\n");
  VOS_EXPECT_ERROR(read_volume(nh), nh,
                   "data file: 'LIST': multi-file data (LIST or a printf-style pattern) is not supported");
  // Control bytes from the header reach the message only escaped.
  const auto p = (dir / "esc.nrrd").string();
  testing::write_text(p, "NRRD0004\ntype: \x1b[2J\x07short\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n");
  const std::string msg = testing::error_of([&] { read_volume(p); });
  EXPECT_EQ(msg.find('\x1b'), std::string::npos) << msg;
  EXPECT_NE(msg.find("\\x1b[2J\\x07short"), std::string::npos) << msg;
  EXPECT_EQ(msg.rfind(p, 0), 0u) << msg;
}

TEST(ReaderDefects, VolumesBeyondTheMemoryLimitAreRefusedBeforeAllocating) {
  const auto dir = temp_dir();
  const auto p = (dir / "v_64x64x64_uint16.raw").string();
  testing::write_file(p, Bytes(std::size_t(64 * 64 * 64 * 2), 1));
  ReadOptions o;
  o.max_memory = 100000;
  VOS_EXPECT_ERROR(read_volume(p, o), p,
                   "needs 512.0 KiB for 64x64x64 uint16 voxels (the voxels), more than the memory limit of 97.7 KiB");
  o.max_memory = 1 << 20;
  EXPECT_EQ(read_volume(p, o).dims(), glm::ivec3(64));
  // gzip: a 1 KB stream may claim a volume of a megabyte; the limit stops it before inflating.
  testing::NiftiSpec s;
  s.dim = {64, 64, 64};
  s.datatype = 512;
  s.bitpix = 16;
  const auto n = (dir / "big.nii.gz").string();
  testing::write_file(
      n, testing::gzip_bytes(testing::concat(testing::nifti_header(s), Bytes(std::size_t(64 * 64 * 64 * 2), 0))));
  o.max_memory = 100000;
  VOS_EXPECT_ERROR(read_volume(n, o), n, "more than the memory limit");
}

}  // namespace
}  // namespace vos
