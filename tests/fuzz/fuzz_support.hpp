// What the fuzz targets share: a file in memory that the project's file
// readers can open by path, and the hook by which a target writes seeds of
// its own (formats no shipped file covers: CDR samples, MCAP recordings).
#pragma once

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace chassis::fuzz {

// A memfd: written in place for every input, opened by path
// ("/proc/self/fd/N") like any file, without touching the disk; or a file of
// a folder of one's choosing.
class MemFile {
 public:
  explicit MemFile(const char* name) : fd_(::memfd_create(name, MFD_CLOEXEC)) {
    if (fd_ < 0) throw std::runtime_error("memfd_create failed");
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  // A real file at `path` instead, for readers that resolve other files
  // against the folder it is in.
  MemFile(const std::string& path, int) : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0600)), path_(path) {
    if (fd_ < 0) throw std::runtime_error("cannot create " + path);
  }
  ~MemFile() { ::close(fd_); }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;

  // Overwrites in place, then cuts the file to n bytes. Not ftruncate(0)
  // first: on a memfd that frees every page (and zaps the mappings of them)
  // only for pwrite to allocate and clear them again; on ext4 it makes the
  // next close start writing the file back (auto_da_alloc). That was a third
  // of mcap_fuzz's time and a fifth of deployment_fuzz's (README.md,
  // "Execution rates").
  void write(const std::uint8_t* data, std::size_t n) {
    std::size_t done = 0;
    while (done < n) {
      const ssize_t k = ::pwrite(fd_, data + done, n - done, static_cast<off_t>(done));
      if (k <= 0) throw std::runtime_error("pwrite failed");
      done += static_cast<std::size_t>(k);
    }
    if (n != size_ && ::ftruncate(fd_, static_cast<off_t>(n)) != 0) throw std::runtime_error("ftruncate failed");
    size_ = n;
  }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::size_t size() const {
    const off_t end = ::lseek(fd_, 0, SEEK_END);
    return end < 0 ? 0 : static_cast<std::size_t>(end);
  }
  [[nodiscard]] int fd() const { return fd_; }

 private:
  int fd_;
  std::string path_;
  std::size_t size_ = 0;  // what the last write() left (a new file is empty)
};

}  // namespace chassis::fuzz

// Defined by a target that generates its seeds: writes them as files into
// `dir` (which exists). run-fuzz.sh calls it through the fuzz binary
// (CHASSIS_FUZZ_WRITE_SEEDS=DIR), the corpus test directly.
extern "C" void chassis_fuzz_write_seeds(const char* dir) __attribute__((weak));
