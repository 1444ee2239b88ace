#include "vos/core/atomic_file.h"

#include <cerrno>
#include <cstring>

#include <unistd.h>

#include "vos/core/error.h"

namespace vos {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  tmp_ = path_ + ".tmp-" + std::to_string(::getpid());
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) throw Error(path_, std::string("cannot create: ") + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(file_);
  if (!committed_) std::remove(tmp_.c_str());
}

void AtomicFile::write(const void* data, std::size_t n) {
  if (!file_) throw Error(path_, "write after the file was finished");
  if (n && std::fwrite(data, 1, n, file_) != n)
    throw Error(path_, std::string("write failed: ") + std::strerror(errno));
}

void AtomicFile::finish() {
  if (!file_) return;
  if (std::fflush(file_) != 0 || ::fsync(fileno(file_)) != 0)
    throw Error(path_, std::string("write failed: ") + std::strerror(errno));
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) throw Error(path_, std::string("write failed: ") + std::strerror(errno));
}

void AtomicFile::commit() {
  finish();
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw Error(path_, std::string("cannot rename temporary file: ") + std::strerror(errno));
  committed_ = true;
}

void write_file_atomic(const std::string& path, std::span<const std::byte> data) {
  AtomicFile f(path);
  f.write(data.data(), data.size());
  f.commit();
}

}  // namespace vos
