#pragma once
// Debian's GDCM (3.0.21) is built with assertions, and on some malformed files its readers call
// abort() (`assert(0 && "Should not happen")`, found by fuzz/fuzz_dicom.cpp). vos therefore
// parses DICOM files itself (io/dicom_dataset.h) and uses GDCM only for its codecs, on the
// fragments vos hands them; a codec may still assert on a corrupt compressed stream that no
// pre-check can foresee. vos cannot recover
// from an abort() inside a library, but it can say what happened: while a GdcmGuard is alive on
// a thread, a SIGABRT raised on that thread ends the process with exit status 1 and one line
//   vos: <file>: the DICOM library (GDCM) aborted while decoding its pixel data: it is corrupt
// (after GDCM's own assertion message) instead of a core dump and exit 134. Outside a guard, or
// on another thread, SIGABRT keeps its previous disposition. Reading comes before any output
// is written, so no temporary file is left behind.
//
// Fuzz builds (VOS_FUZZ) leave the handler out, so libFuzzer still sees the abort as a finding
// and saves the input.
#include <string>

namespace vos::io {

class GdcmGuard {
public:
  explicit GdcmGuard(const std::string& path);
  ~GdcmGuard();
  GdcmGuard(const GdcmGuard&) = delete;
  GdcmGuard& operator=(const GdcmGuard&) = delete;

private:
  std::string message_;
  const std::string* previous_;
};

}  // namespace vos::io
