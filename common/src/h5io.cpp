// HDF5 files that pass between stages: particle models and results. The schema is documented
// in docs/file-formats.md; a test keeps that document and this code in agreement.
//
// Integrity: every file starts with a 512-byte HDF5 user block holding a shiprk header (magic,
// schema version, kind, length and the FNV-1a 64 hash of every byte after the block), written
// with plain POSIX I/O after HDF5 has closed the file. Readers check it with plain reads before
// HDF5 sees the file, because libhdf5 1.10.8 crashes or hangs on some damaged structures it does
// not checksum itself; a damaged, truncated, unfinished or foreign file is refused with a
// message saying which.
//
// Atomicity: files are written to PATH.tmp in the same directory and renamed to PATH only after
// the HDF5 file has been closed, its header written and synced, so PATH is either the old file
// or a complete new one.

#include <fcntl.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "shiprk/error.hpp"
#include "shiprk/material_model.hpp"
#include "shiprk/results.hpp"

#ifndef SHIPRK_VERSION
#define SHIPRK_VERSION "unknown"
#endif

namespace shiprk {
namespace {

// Checksums hash the bytes as they lie in memory, which equal the little-endian bytes in the
// file only on a little-endian host.
static_assert(std::endian::native == std::endian::little, "checksums assume a little-endian host");

constexpr const char* kModelKind = "shiprk-model";
constexpr const char* kResultsKind = "shiprk-results";
constexpr const char* kCheckpointKind = "shiprk-checkpoint";

// ---- checksums ---------------------------------------------------------------------------

constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ULL;
constexpr std::uint64_t kFnvPrime = 0x100000001b3ULL;

std::uint64_t fnv1a(const void* data, std::size_t bytes, std::uint64_t h = kFnvOffset) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= kFnvPrime;
  }
  return h;
}

std::string hex(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// ---- HDF5 errors and handles -------------------------------------------------------------

void silenceHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

// HDF5 1.10.8 crashes (SIGSEGV in H5F__close_cb) in its exit handler when a file whose close
// failed, as on a full disk, is still in its ID table: a run that stopped cleanly on ENOSPC then
// died with status 139 instead of its own. Every file is closed by shiprk itself (RAII), so the
// exit handler has nothing to do; keep HDF5 from registering it (before HDF5 initialises).
[[maybe_unused]] const bool kNoHdf5ExitHandler = [] {
  (void)H5dont_atexit();
  return true;
}();

herr_t innermostError(unsigned n, const H5E_error2_t* err, void* data) {
  if (n != 0) return 0;
  auto& out = *static_cast<std::string*>(data);
  if (err->desc && *err->desc) {
    out = err->desc;
  } else {
    char msg[256] = {0};
    if (H5Eget_msg(err->min_num, nullptr, msg, sizeof msg) > 0) out = msg;
  }
  return 0;
}

/// The most specific message on HDF5's error stack (then cleared): that is the one that says
/// "truncated file" or "No space left on device".
std::string hdf5Detail() {
  std::string detail;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermostError, &detail);
  H5Eclear2(H5E_DEFAULT);
  // System call failures read "file write failed: time = <ctime with newline>, ..., errno = 28,
  // error message = 'No space left on device', ...": keep what failed and the system's reason.
  const std::string tag = "error message = '";
  const std::size_t at = detail.find(tag);
  if (at != std::string::npos) {
    const std::size_t end = detail.find('\'', at + tag.size());
    const std::size_t colon = detail.find(':');
    detail = detail.substr(0, std::min(colon, at)) + ": " +
             detail.substr(at + tag.size(), end == std::string::npos ? end : end - at - tag.size());
  }
  std::replace(detail.begin(), detail.end(), '\n', ' ');
  return detail;
}

[[noreturn]] void fail(const std::string& file, const std::string& op, const std::string& object) {
  const std::string detail = hdf5Detail();
  std::string msg = file + ": HDF5 " + op + " failed";
  if (!object.empty()) msg += " on " + object;
  if (!detail.empty()) msg += ": " + detail;
  throw Error(msg);
}

class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid() = default;
  Hid(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Hid(Hid&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), closer_(o.closer_) {}
  Hid& operator=(Hid&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      closer_ = o.closer_;
    }
    return *this;
  }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  ~Hid() { reset(); }
  hid_t get() const { return id_; }
  hid_t release() { return std::exchange(id_, H5I_INVALID_HID); }
  void reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = H5I_INVALID_HID;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

std::string child(const std::string& where, const std::string& name) {
  return (where.empty() || where == "/") ? "/" + name : where + "/" + name;
}

/// HDF5 link names may not contain '/' and "." means the group itself.
void checkLinkName(const std::string& name, const std::string& what) {
  if (name.empty() || name == "." || name.find('/') != std::string::npos)
    throw Error(what + " '" + name + "' cannot be stored: names must be non-empty, not '.', and " +
                "contain no '/'");
}

std::string shapeText(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return "scalar";
  std::string s;
  for (std::size_t d = 0; d < dims.size(); ++d)
    s += (d ? "x" : "") + std::to_string(static_cast<unsigned long long>(dims[d]));
  return s;
}

/// Transfer properties for n variable-length strings. HDF5 otherwise allocates and zeroes
/// 2 MB of conversion buffers per string dataset, which costs more than the rest of a model.
Hid stringTransfer(std::size_t n, const std::string& file, const std::string& object) {
  Hid dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  if (dxpl.get() < 0) fail(file, "H5Pcreate", object);
  const std::size_t bytes = std::min<std::size_t>(std::size_t{1} << 20, 64 * n + 1024);
  if (H5Pset_buffer(dxpl.get(), bytes, nullptr, nullptr) < 0) fail(file, "H5Pset_buffer", object);
  return dxpl;
}

/// Reads n strings of file type `type` from a dataset or an attribute, fixed or variable length.
std::vector<std::string> readStrings(hid_t obj, bool isAttribute, hid_t type, hid_t space,
                                     std::size_t n, const std::string& file,
                                     const std::string& object) {
  std::vector<std::string> out(n);
  if (n == 0) return out;
  const char* op = isAttribute ? "H5Aread" : "H5Dread";
  Hid mem(H5Tcopy(type), H5Tclose);
  if (mem.get() < 0) fail(file, "H5Tcopy", object);
  const Hid transfer = stringTransfer(n, file, object);
  const htri_t variable = H5Tis_variable_str(type);
  if (variable < 0) fail(file, "H5Tis_variable_str", object);
  if (variable > 0) {
    std::vector<char*> ptrs(n, nullptr);
    const herr_t st = isAttribute
                          ? H5Aread(obj, mem.get(), ptrs.data())
                          : H5Dread(obj, mem.get(), H5S_ALL, H5S_ALL, transfer.get(), ptrs.data());
    if (st < 0) fail(file, op, object);
    for (std::size_t i = 0; i < n; ++i)
      if (ptrs[i]) out[i] = ptrs[i];
    H5Dvlen_reclaim(mem.get(), space, H5P_DEFAULT, ptrs.data());
  } else {
    const std::size_t size = H5Tget_size(type);
    std::vector<char> buf(n * size);
    const herr_t st = isAttribute
                          ? H5Aread(obj, mem.get(), buf.data())
                          : H5Dread(obj, mem.get(), H5S_ALL, H5S_ALL, transfer.get(), buf.data());
    if (st < 0) fail(file, op, object);
    const bool spacePadded = H5Tget_strpad(type) == H5T_STR_SPACEPAD;
    for (std::size_t i = 0; i < n; ++i) {
      const char* p = buf.data() + i * size;
      std::size_t len = strnlen(p, size);
      if (spacePadded)
        while (len > 0 && p[len - 1] == ' ') --len;
      out[i].assign(p, len);
    }
  }
  return out;
}

// ---- the shiprk header: whole-file integrity before HDF5 reads a byte -----------------------

// HDF5 1.10.8 decodes structures it does not checksum (global heap collections, the fractal
// heap blocks of dense link storage) without checking them: fuzzing found an endless loop and
// an invalid free inside libhdf5 on damaged files. So every file starts with a 512-byte HDF5
// user block (HDF5 leaves it to the application) holding a header with the FNV-1a 64 hash of
// all bytes after it. It is written with plain POSIX I/O once HDF5 has closed the file, and
// readers check it with plain reads before H5Fopen. Layout in docs/file-formats.md#integrity.
constexpr std::size_t kUserBlock = 512;
constexpr unsigned char kMagic[8] = {'S', 'H', 'I', 'P', 'R', 'K', 0, 0};
constexpr unsigned char kHdf5Signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
constexpr std::uint32_t kHeaderModel = 1, kHeaderResults = 2, kHeaderCheckpoint = 3;
// Field offsets in the header; bytes 40..511 are zero.
constexpr std::size_t kAtSchema = 8, kAtKind = 12, kAtLength = 16, kAtHash = 24, kAtHeaderHash = 32,
                      kHeaderEnd = 40;

template <class T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);  // little-endian host (static_assert above)
  return v;
}
template <class T>
void store(unsigned char* p, T v) {
  std::memcpy(p, &v, sizeof v);
}

/// FNV-1a 64 of the whole user block except the 8 bytes that hold this hash.
std::uint64_t headerHash(const unsigned char* block) {
  const std::uint64_t h = fnv1a(block, kAtHeaderHash);
  return fnv1a(block + kHeaderEnd, kUserBlock - kHeaderEnd, h);
}

/// A POSIX file descriptor, closed on scope exit.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  /// Closes now and reports the result: on NFS a failed write may only show here.
  int close() { return ::close(std::exchange(fd_, -1)); }

 private:
  int fd_;
};

std::string systemError() { return std::strerror(errno); }

/// pread that retries short reads; false when the file ends before `bytes`.
bool readAt(int fd, unsigned char* out, std::size_t bytes, std::uint64_t at,
            const std::string& path) {
  while (bytes > 0) {
    const ssize_t got = ::pread(fd, out, bytes, static_cast<off_t>(at));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw Error(path + ": cannot read: " + systemError());
    if (got == 0) return false;
    out += got;
    at += static_cast<std::uint64_t>(got);
    bytes -= static_cast<std::size_t>(got);
  }
  return true;
}

/// FNV-1a 64 of `length` bytes from byte `from` on, read in 1 MiB pieces (not mapped: a file
/// that shrinks while it is read is then a read error, not a SIGBUS).
std::uint64_t hashBytes(int fd, std::uint64_t from, std::uint64_t length, const std::string& path) {
  std::vector<unsigned char> buf(std::size_t{1} << 20);
  std::uint64_t h = kFnvOffset;
  for (std::uint64_t done = 0; done < length;) {
    const std::size_t n =
        static_cast<std::size_t>(std::min<std::uint64_t>(buf.size(), length - done));
    if (!readAt(fd, buf.data(), n, from + done, path))
      throw Error(path + ": the file is truncated: it shrank while it was read");
    h = fnv1a(buf.data(), n, h);
    done += n;
  }
  return h;
}

// Bytes of shiprk files this process has written (sealed), for bytesWritten() and the test hook.
std::uint64_t gBytesWritten = 0;

/// Test hook (docs/reliability.md): with SHIPRK_FAIL_WRITE_AFTER_BYTES=N in the environment, a
/// file whose bytes take this process's total past N fails as a full disk would, and so does
/// every later one. The environment is read at each file, so a test may set it at run time.
void chargeWrite(const std::string& path, std::uint64_t size) {
  gBytesWritten += size;
  const char* env = std::getenv("SHIPRK_FAIL_WRITE_AFTER_BYTES");
  if (!env || !*env) return;
  std::uint64_t limit = 0;
  const char* end = env + std::strlen(env);
  const auto [at, ec] = std::from_chars(env, end, limit);
  if (ec != std::errc() || at != end)
    throw Error(std::string("SHIPRK_FAIL_WRITE_AFTER_BYTES='") + env +
                "' is not a whole number of bytes (it is a test hook; unset it)");
  if (gBytesWritten > limit)
    throw Error(path + ": write failed: No space left on device (injected by " +
                "SHIPRK_FAIL_WRITE_AFTER_BYTES=" + env + ")");
}

/// Writes the header into the user block of the closed HDF5 file `path` and syncs it to disk.
void sealFile(const std::string& path, std::uint32_t kind) {
  Fd fd(::open(path.c_str(), O_RDWR | O_CLOEXEC));
  if (fd.get() < 0)
    throw Error(path + ": cannot open to write the shiprk header: " + systemError());
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw Error(path + ": cannot stat: " + systemError());
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size < kUserBlock + sizeof kHdf5Signature)
    throw Error(path + ": HDF5 wrote only " + std::to_string(size) + " bytes");
  chargeWrite(path, size);
  unsigned char block[kUserBlock] = {};
  std::memcpy(block, kMagic, sizeof kMagic);
  store<std::uint32_t>(block + kAtSchema, ParticleModel::kSchemaVersion);
  store<std::uint32_t>(block + kAtKind, kind);
  store<std::uint64_t>(block + kAtLength, size - kUserBlock);
  store<std::uint64_t>(block + kAtHash, hashBytes(fd.get(), kUserBlock, size - kUserBlock, path));
  store<std::uint64_t>(block + kAtHeaderHash, headerHash(block));
  for (std::size_t done = 0; done < kUserBlock;) {
    const ssize_t put =
        ::pwrite(fd.get(), block + done, kUserBlock - done, static_cast<off_t>(done));
    if (put < 0 && errno == EINTR) continue;
    if (put <= 0) throw Error(path + ": cannot write the shiprk header: " + systemError());
    done += static_cast<std::size_t>(put);
  }
  if (::fsync(fd.get()) != 0) throw Error(path + ": fsync failed: " + systemError());
  if (fd.close() != 0) throw Error(path + ": close failed: " + systemError());
}

/// Checks PATH's header (and, with `data`, the hash of every byte after it) with plain reads
/// and returns its kind. Throws shiprk::Error saying what the file is not.
std::string checkHeader(const std::string& path, bool data) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": cannot open: no such file");
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw Error(path + ": cannot open: " + systemError());
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw Error(path + ": cannot stat: " + systemError());
  if (!S_ISREG(st.st_mode)) throw Error(path + ": not a regular file");
  const auto size = static_cast<std::uint64_t>(st.st_size);
  unsigned char block[kUserBlock] = {};
  const std::size_t got = static_cast<std::size_t>(std::min<std::uint64_t>(size, kUserBlock));
  if (!readAt(fd.get(), block, got, 0, path))
    throw Error(path + ": the file is truncated: it shrank while it was read");
  const std::string expected = std::string(": this shiprk reads schema version ") +
                               std::to_string(ParticleModel::kSchemaVersion) + " files";
  if (got < sizeof kMagic || std::memcmp(block, kMagic, sizeof kMagic) != 0) {
    if (got >= sizeof kHdf5Signature &&
        std::memcmp(block, kHdf5Signature, sizeof kHdf5Signature) == 0)
      throw Error(path + ": an HDF5 file without a shiprk header: not a shiprk file, or written " +
                  "with schema version 1, this shiprk reads version " +
                  std::to_string(ParticleModel::kSchemaVersion) + " (write it again)");
    if (got == kUserBlock &&
        std::all_of(block, block + kUserBlock, [](unsigned char b) { return b == 0; }))
      throw Error(path + ": not closed: the run that wrote it did not finish (the shiprk " +
                  "header is written when the file is closed)");
    if (got == kUserBlock && size >= kUserBlock + sizeof kHdf5Signature) {
      unsigned char sig[sizeof kHdf5Signature];
      if (readAt(fd.get(), sig, sizeof sig, kUserBlock, path) &&
          std::memcmp(sig, kHdf5Signature, sizeof sig) == 0)
        throw Error(path + ": the file is corrupted, or not a shiprk file: HDF5 data follows " +
                    "its 512-byte user block, but the block does not start with the shiprk magic");
    }
    throw Error(path + ": not a shiprk file (no shiprk header, not an HDF5 file; expected a " +
                "shiprk model or results file)");
  }
  if (got < kUserBlock)
    throw Error(path + ": the file is truncated: " + std::to_string(size) + " of at least " +
                std::to_string(kUserBlock) + " bytes");
  const std::uint64_t storedHeaderHash = load<std::uint64_t>(block + kAtHeaderHash);
  if (headerHash(block) != storedHeaderHash)
    throw Error(path + ": checksum mismatch: the file is corrupted (its shiprk header: expected " +
                hex(storedHeaderHash) + ", found " + hex(headerHash(block)) + ")");
  const std::uint32_t schema = load<std::uint32_t>(block + kAtSchema);
  if (schema != static_cast<std::uint32_t>(ParticleModel::kSchemaVersion))
    throw Error(path + ": written with schema version " + std::to_string(schema) +
                ", this shiprk reads version " + std::to_string(ParticleModel::kSchemaVersion));
  const std::uint32_t kind = load<std::uint32_t>(block + kAtKind);
  if (kind != kHeaderModel && kind != kHeaderResults && kind != kHeaderCheckpoint)
    throw Error(path + ": not a shiprk model, results or checkpoint file (kind " +
                std::to_string(kind) + " in its header)");
  const std::uint64_t length = load<std::uint64_t>(block + kAtLength);
  const std::uint64_t whole = length + kUserBlock;
  if (size - kUserBlock < length)
    throw Error(path + ": the file is truncated: " + std::to_string(size) + " of " +
                std::to_string(whole) + " bytes");
  if (size > whole)
    throw Error(path + ": the file is corrupted: it has " + std::to_string(size) +
                " bytes, its header says " + std::to_string(whole));
  if (data) {
    const std::uint64_t stored = load<std::uint64_t>(block + kAtHash);
    const std::uint64_t found = hashBytes(fd.get(), kUserBlock, length, path);
    if (found != stored)
      throw Error(path + ": checksum mismatch: the file is corrupted (expected " + hex(stored) +
                  ", found " + hex(found) + ")");
  }
  return kind == kHeaderModel     ? kModelKind
         : kind == kHeaderResults ? kResultsKind
                                  : kCheckpointKind;
}

// ---- writer ------------------------------------------------------------------------------

class H5Writer {
 public:
  /// `mpiComm` ≥ 0 (an MPI_Comm_c2f handle; parallel HDF5 only): every rank of that
  /// communicator opens the file together (MPI-IO); metadata calls are collective, and only
  /// rank 0 writes the data of whole datasets (rows() writes each rank's part).
  H5Writer(std::string path, const char* kind, int mpiComm = -1)
      : path_(std::move(path)), kind_(kind), mpiComm_(mpiComm) {
    silenceHdf5();
    Hid fapl(check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate", ""), H5Pclose);
    if (mpiComm_ >= 0) {
#ifdef H5_HAVE_PARALLEL
      const MPI_Comm c = MPI_Comm_f2c(mpiComm_);
      MPI_Comm_rank(c, &rank_);
      check(H5Pset_fapl_mpio(fapl.get(), c, MPI_INFO_NULL), "H5Pset_fapl_mpio", "");
#else
      throw Error(path_ + ": this HDF5 library is not parallel (H5Pset_fapl_mpio)");
#endif
    }
    // 1.8 object headers hold large attribute sets densely and carry checksums of their own.
    check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST),
          "H5Pset_libver_bounds", "");
    check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), "H5Pset_fclose_degree", "");
    // Lock where the file system can (HDF5's default), go on where it cannot (some NFS mounts).
    check(H5Pset_file_locking(fapl.get(), true, true), "H5Pset_file_locking", "");
    Hid fcpl(check(H5Pcreate(H5P_FILE_CREATE), "H5Pcreate", ""), H5Pclose);
    check(H5Pset_userblock(fcpl.get(), kUserBlock), "H5Pset_userblock", "");
    file_ =
        Hid(check(H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), "H5Fcreate", ""),
            H5Fclose);
    string_ = Hid(check(H5Tcopy(H5T_C_S1), "H5Tcopy", ""), H5Tclose);
    check(H5Tset_size(string_.get(), H5T_VARIABLE), "H5Tset_size", "");
    check(H5Tset_cset(string_.get(), H5T_CSET_UTF8), "H5Tset_cset", "");
    // Every dataset is written whole in one H5Dwrite, so a fill would write the data twice.
    dcpl_ = Hid(check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate", ""), H5Pclose);
    check(H5Pset_fill_time(dcpl_.get(), H5D_FILL_TIME_NEVER), "H5Pset_fill_time", "");
  }

  const std::string& path() const { return path_; }
  hid_t file() const { return file_.get(); }

  Hid group(hid_t loc, const std::string& where, const std::string& name) {
    return Hid(check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                     "H5Gcreate2", child(where, name)),
               H5Gclose);
  }

  /// Rows [offset, offset + count) of a 1-D dataset of `total` doubles, from `mine` (this
  /// rank's part; the whole array in a file of one process).
  void rows(hid_t loc, const std::string& where, const std::string& name, const double* mine,
            std::size_t offset, std::size_t count, std::size_t total, const char* units) {
    const std::string object = child(where, name);
    const hsize_t dims[1] = {total};
    Hid space(check(H5Screate_simple(1, dims, nullptr), "H5Screate_simple", object), H5Sclose);
    Hid ds(check(H5Dcreate2(loc, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                            dcpl_.get(), H5P_DEFAULT),
                 "H5Dcreate2", object),
           H5Dclose);
    if (count > 0) {
      const hsize_t start[1] = {offset}, n[1] = {count};
      check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, n, nullptr),
            "H5Sselect_hyperslab", object);
      Hid mem(check(H5Screate_simple(1, n, nullptr), "H5Screate_simple", object), H5Sclose);
      check(H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, mem.get(), space.get(), H5P_DEFAULT, mine),
            "H5Dwrite", object);
    }
    attribute(ds.get(), object, "units", std::string(units));
  }

  /// Whether this process is rank 0 of the file's communicator (or writes alone).
  bool first() const { return rank_ == 0; }
  int communicator() const { return mpiComm_; }

  /// rows × cols doubles (cols = 0: a 1-D array of rows values).
  void doubles(hid_t loc, const std::string& where, const std::string& name, const double* data,
               std::size_t rows, std::size_t cols, const char* units) {
    dataset(loc, where, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, rows, cols, units);
  }
  void doubles(hid_t loc, const std::string& where, const std::string& name,
               const std::vector<double>& v, std::size_t cols, const char* units) {
    doubles(loc, where, name, v.data(), cols ? v.size() / cols : v.size(), cols, units);
  }
  void ints(hid_t loc, const std::string& where, const std::string& name, const std::vector<int>& v,
            const char* units) {
    dataset(loc, where, name, H5T_STD_I32LE, H5T_NATIVE_INT, v.data(), v.size(), 0, units);
  }
  void int64s(hid_t loc, const std::string& where, const std::string& name,
              const std::int64_t* data, std::size_t n, const char* units) {
    dataset(loc, where, name, H5T_STD_I64LE, H5T_NATIVE_INT64, data, n, 0, units);
  }
  void strings(hid_t loc, const std::string& where, const std::string& name,
               const std::vector<std::string>& v) {
    std::vector<const char*> ptrs(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) ptrs[i] = v[i].c_str();
    dataset(loc, where, name, string_.get(), string_.get(), ptrs.data(), v.size(), 0, "1");
  }

  void attribute(hid_t obj, const std::string& object, const char* name, const std::string& v) {
    const char* p = v.c_str();
    attributeRaw(obj, object, name, string_.get(), string_.get(), &p, 0);
  }
  void attribute(hid_t obj, const std::string& object, const char* name, double v) {
    attributeRaw(obj, object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v, 0);
  }
  void attribute(hid_t obj, const std::string& object, const char* name, int v) {
    attributeRaw(obj, object, name, H5T_STD_I32LE, H5T_NATIVE_INT, &v, 0);
  }
  void attribute(hid_t obj, const std::string& object, const char* name, std::int64_t v) {
    attributeRaw(obj, object, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v, 0);
  }
  void attribute(hid_t obj, const std::string& object, const char* name, std::uint64_t v) {
    attributeRaw(obj, object, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &v, 0);
  }
  void attribute(hid_t obj, const std::string& object, const char* name, const Vec3& v) {
    attributeRaw(obj, object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), 3);
  }

  /// Root attributes kind, schema_version, shiprk_version.
  void header() {
    attribute(file(), "/", "kind", std::string(kind_));
    attribute(file(), "/", "schema_version", ParticleModel::kSchemaVersion);
    attribute(file(), "/", "shiprk_version", std::string(SHIPRK_VERSION));
  }

  /// Flush, close, write the shiprk header. The file is complete on disk when this returns.
  void finish() {
    check(H5Fflush(file(), H5F_SCOPE_GLOBAL), "H5Fflush", "");
    if (H5Fclose(file_.release()) < 0) fail(path_, "H5Fclose", "");
    if (rank_ != 0) return;  // a file written by several ranks: rank 0 seals it
    const std::string k = kind_;
    sealFile(path_, k == kModelKind     ? kHeaderModel
                    : k == kResultsKind ? kHeaderResults
                                        : kHeaderCheckpoint);
  }

  hid_t check(hid_t id, const char* op, const std::string& object) const {
    if (id < 0) fail(path_, op, object);
    return id;
  }

 private:
  void dataset(hid_t loc, const std::string& where, const std::string& name, hid_t fileType,
               hid_t memType, const void* data, std::size_t rows, std::size_t cols,
               const char* units) {
    const std::string object = child(where, name);
    const hsize_t dims[2] = {rows, cols};
    Hid space(check(H5Screate_simple(cols ? 2 : 1, dims, nullptr), "H5Screate_simple", object),
              H5Sclose);
    // HDF5 refuses variable-length strings without a fill value; they are small anyway.
    const hid_t dcpl = fileType == string_.get() ? H5P_DEFAULT : dcpl_.get();
    Hid ds(
        check(H5Dcreate2(loc, name.c_str(), fileType, space.get(), H5P_DEFAULT, dcpl, H5P_DEFAULT),
              "H5Dcreate2", object),
        H5Dclose);
    const std::size_t n = rows * (cols ? cols : 1);
    if (n > 0 && rank_ == 0) {  // independent I/O: one rank writes a dataset that all hold
      const Hid dxpl = fileType == string_.get() ? stringTransfer(n, path_, object) : Hid();
      check(H5Dwrite(ds.get(), memType, H5S_ALL, H5S_ALL, dxpl.get() < 0 ? H5P_DEFAULT : dxpl.get(),
                     data),
            "H5Dwrite", object);
    }
    attribute(ds.get(), object, "units", std::string(units));
  }

  void attributeRaw(hid_t obj, const std::string& object, const char* name, hid_t fileType,
                    hid_t memType, const void* data, hsize_t n) {
    const std::string key = object + "@" + name;
    Hid space(
        check(n == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), "H5Screate", key),
        H5Sclose);
    Hid a(check(H5Acreate2(obj, name, fileType, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                "H5Acreate2", key),
          H5Aclose);
    check(H5Awrite(a.get(), memType, data), "H5Awrite", key);
  }

  std::string path_;
  const char* kind_;
  int mpiComm_ = -1, rank_ = 0;
  Hid file_, string_, dcpl_;
};

// ---- reader ------------------------------------------------------------------------------
class H5Reader {
 public:
  /// Checks PATH's shiprk header and the hash of all its bytes, then opens it with HDF5
  /// read-only and checks that the root attributes agree with the header.
  explicit H5Reader(std::string path) : path_(std::move(path)) {
    kind_ = checkHeader(path_, true);
    silenceHdf5();
    Hid fapl(check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate", ""), H5Pclose);
    check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), "H5Pset_fclose_degree", "");
    // Lock where the file system can (HDF5's default), go on where it cannot (some NFS mounts).
    check(H5Pset_file_locking(fapl.get(), true, true), "H5Pset_file_locking", "");
    const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, fapl.get());
    if (f < 0)
      throw Error(path_ + ": cannot open the HDF5 file (HDF5 H5Fopen: " + hdf5Detail() + ")");
    file_ = Hid(f, H5Fclose);
    // The hash matched, so these can only differ if another program wrote a shiprk header.
    const std::string kind = attrString(f, "/", "kind");
    const std::int64_t version = attrInt64(f, "/", "schema_version");
    if (kind != kind_ || version != ParticleModel::kSchemaVersion)
      throw Error(path_ + ": the root attributes (kind '" + kind + "', schema version " +
                  std::to_string(version) + ") disagree with the shiprk header (" + kind_ +
                  ", version " + std::to_string(ParticleModel::kSchemaVersion) + ")");
  }

  const std::string& path() const { return path_; }
  const std::string& kind() const { return kind_; }
  hid_t file() const { return file_.get(); }

  hid_t check(hid_t id, const char* op, const std::string& object) const {
    if (id < 0) fail(path_, op, object);
    return id;
  }

  bool exists(hid_t loc, const std::string& where, const std::string& name) const {
    const htri_t e = H5Lexists(loc, name.c_str(), H5P_DEFAULT);
    if (e < 0) fail(path_, "H5Lexists", child(where, name));
    return e > 0;
  }

  Hid group(hid_t loc, const std::string& where, const std::string& name) const {
    const std::string object = child(where, name);
    if (!exists(loc, where, name)) throw Error(path_ + ": missing group " + object);
    return Hid(check(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), "H5Gopen2", object), H5Gclose);
  }

  /// Names of the links in a group, in byte-wise order.
  std::vector<std::string> linkNames(hid_t group, const std::string& object) const {
    H5G_info_t info;
    check(H5Gget_info(group, &info), "H5Gget_info", object);
    std::vector<std::string> names(info.nlinks);
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      const ssize_t len =
          H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
      if (len < 0) fail(path_, "H5Lget_name_by_idx", object);
      std::string s(static_cast<std::size_t>(len) + 1, '\0');
      if (H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, s.data(), s.size(),
                             H5P_DEFAULT) < 0)
        fail(path_, "H5Lget_name_by_idx", object);
      s.resize(static_cast<std::size_t>(len));
      names[i] = std::move(s);
    }
    return names;
  }

  /// rows × cols doubles (cols = 0: 1-D); `rows` receives the number of rows.
  std::vector<double> doubles(hid_t loc, const std::string& where, const std::string& name,
                              std::size_t cols, std::size_t* rows = nullptr) const {
    return numeric<double>(loc, where, name, cols, H5T_FLOAT, H5T_NATIVE_DOUBLE, "float64", rows);
  }
  std::vector<int> ints(hid_t loc, const std::string& where, const std::string& name) const {
    return numeric<int>(loc, where, name, 0, H5T_INTEGER, H5T_NATIVE_INT, "int32", nullptr);
  }
  std::vector<std::int64_t> int64s(hid_t loc, const std::string& where,
                                   const std::string& name) const {
    return numeric<std::int64_t>(loc, where, name, 0, H5T_INTEGER, H5T_NATIVE_INT64, "int64",
                                 nullptr);
  }
  /// Exactly `count` doubles of a 1-D dataset into `out` (no copy: checkpoints are large).
  void doublesInto(hid_t loc, const std::string& where, const std::string& name, void* out,
                   std::size_t count) const {
    const std::string object = child(where, name);
    Hid ds = open(loc, where, name);
    Hid space(check(H5Dget_space(ds.get()), "H5Dget_space", object), H5Sclose);
    const std::vector<hsize_t> dims = shape(space.get(), object);
    if (dims.size() != 1 || dims[0] != count)
      throw Error(path_ + ": dataset " + object + " has shape " + shapeText(dims) + ", expected " +
                  std::to_string(count) + " values");
    Hid type(check(H5Dget_type(ds.get()), "H5Dget_type", object), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_FLOAT || H5Tget_size(type.get()) != sizeof(double))
      throw Error(path_ + ": dataset " + object + " is not float64");
    if (count > 0)
      check(H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out), "H5Dread",
            object);
  }
  std::vector<std::string> strings(hid_t loc, const std::string& where,
                                   const std::string& name) const {
    const std::string object = child(where, name);
    Hid ds = open(loc, where, name);
    Hid space(check(H5Dget_space(ds.get()), "H5Dget_space", object), H5Sclose);
    const std::vector<hsize_t> dims = shape(space.get(), object);
    if (dims.size() != 1)
      throw Error(path_ + ": dataset " + object + " has shape " + shapeText(dims) +
                  ", expected a 1-D array of strings");
    Hid type(check(H5Dget_type(ds.get()), "H5Dget_type", object), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING)
      throw Error(path_ + ": dataset " + object + " does not hold strings");
    return readStrings(ds.get(), false, type.get(), space.get(), dims[0], path_, object);
  }

  std::string attrString(hid_t obj, const std::string& object, const char* name) const {
    const std::string key = object + "@" + name;
    Hid a = openAttribute(obj, object, name);
    Hid type(check(H5Aget_type(a.get()), "H5Aget_type", key), H5Tclose);
    Hid space(check(H5Aget_space(a.get()), "H5Aget_space", key), H5Sclose);
    if (H5Tget_class(type.get()) != H5T_STRING || H5Sget_simple_extent_npoints(space.get()) != 1)
      throw Error(path_ + ": attribute " + key + " is not a single string");
    return readStrings(a.get(), true, type.get(), space.get(), 1, path_, key)[0];
  }
  double attrDouble(hid_t obj, const std::string& object, const char* name) const {
    double v = 0.0;
    attrNumeric(obj, object, name, H5T_FLOAT, H5T_NATIVE_DOUBLE, &v, 1);
    return v;
  }
  std::int64_t attrInt64(hid_t obj, const std::string& object, const char* name) const {
    std::int64_t v = 0;
    attrNumeric(obj, object, name, H5T_INTEGER, H5T_NATIVE_INT64, &v, 1);
    return v;
  }
  Vec3 attrVec3(hid_t obj, const std::string& object, const char* name) const {
    Vec3 v{};
    attrNumeric(obj, object, name, H5T_FLOAT, H5T_NATIVE_DOUBLE, v.data(), 3);
    return v;
  }

 private:
  Hid open(hid_t loc, const std::string& where, const std::string& name) const {
    const std::string object = child(where, name);
    if (!exists(loc, where, name)) throw Error(path_ + ": missing dataset " + object);
    return Hid(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "H5Dopen2", object), H5Dclose);
  }

  std::vector<hsize_t> shape(hid_t space, const std::string& object) const {
    const int rank = H5Sget_simple_extent_ndims(space);
    if (rank < 0) fail(path_, "H5Sget_simple_extent_ndims", object);
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0 && H5Sget_simple_extent_dims(space, dims.data(), nullptr) < 0)
      fail(path_, "H5Sget_simple_extent_dims", object);
    return dims;
  }

  template <class T>
  std::vector<T> numeric(hid_t loc, const std::string& where, const std::string& name,
                         std::size_t cols, H5T_class_t cls, hid_t memType, const char* typeName,
                         std::size_t* rows) const {
    const std::string object = child(where, name);
    Hid ds = open(loc, where, name);
    Hid space(check(H5Dget_space(ds.get()), "H5Dget_space", object), H5Sclose);
    const std::vector<hsize_t> dims = shape(space.get(), object);
    if (dims.size() != (cols ? 2u : 1u) || (cols && dims[1] != cols))
      throw Error(path_ + ": dataset " + object + " has shape " + shapeText(dims) + ", expected " +
                  (cols ? "n x " + std::to_string(cols) : "a 1-D array"));
    Hid type(check(H5Dget_type(ds.get()), "H5Dget_type", object), H5Tclose);
    // Read without conversion: a file is written in these types.
    if (H5Tget_class(type.get()) != cls || H5Tget_size(type.get()) != sizeof(T))
      throw Error(path_ + ": dataset " + object + " is not " + typeName);
    std::vector<T> v(static_cast<std::size_t>(dims[0]) * (cols ? cols : 1));
    if (!v.empty())
      check(H5Dread(ds.get(), memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "H5Dread", object);
    if (rows) *rows = static_cast<std::size_t>(dims[0]);
    return v;
  }

  Hid openAttribute(hid_t obj, const std::string& object, const char* name) const {
    const std::string key = object + "@" + name;
    const htri_t has = H5Aexists(obj, name);
    if (has < 0) fail(path_, "H5Aexists", key);
    if (has == 0) throw Error(path_ + ": missing attribute " + key);
    return Hid(check(H5Aopen(obj, name, H5P_DEFAULT), "H5Aopen", key), H5Aclose);
  }

  void attrNumeric(hid_t obj, const std::string& object, const char* name, H5T_class_t cls,
                   hid_t memType, void* out, hssize_t n) const {
    const std::string key = object + "@" + name;
    Hid a = openAttribute(obj, object, name);
    Hid type(check(H5Aget_type(a.get()), "H5Aget_type", key), H5Tclose);
    Hid space(check(H5Aget_space(a.get()), "H5Aget_space", key), H5Sclose);
    if (H5Tget_class(type.get()) != cls || H5Sget_simple_extent_npoints(space.get()) != n)
      throw Error(path_ + ": attribute " + key + " is not " + (n == 1 ? "a " : "") +
                  (cls == H5T_FLOAT ? "floating-point" : "integer") +
                  (n == 1 ? " number" : " array of " + std::to_string(n)));
    check(H5Aread(a.get(), memType, out), "H5Aread", key);
  }

  std::string path_;
  std::string kind_;
  Hid file_;
};

// ---- the model group ---------------------------------------------------------------------

struct MaterialField {
  const char* name;
  double Material::*member;
  const char* units;
};
const MaterialField kMaterialFields[] = {
    {"youngs_modulus", &Material::youngsModulus, "Pa"},
    {"poisson_ratio", &Material::poissonRatio, "1"},
    {"density", &Material::density, "kg/m^3"},
    {"yield_stress", &Material::yieldStress, "Pa"},
    {"isotropic_hardening", &Material::isotropicHardening, "Pa"},
    {"kinematic_hardening", &Material::kinematicHardening, "Pa"},
    {"cowper_symonds_c", &Material::cowperSymondsC, "1/s"},
    {"cowper_symonds_p", &Material::cowperSymondsP, "1"},
    {"failure_strain", &Material::failureStrain, "1"},
    {"shear_correction", &Material::shearCorrection, "1"},
};

void writeModelGroup(H5Writer& w, const ParticleModel& m) {
  for (const auto& [name, ids] : m.particleSets) checkLinkName(name, "particle set");
  const std::size_t n = m.numParticles();
  Hid g = w.group(w.file(), "/", "model");
  const std::string root = "/model";
  w.attribute(g.get(), root, "scene_text", m.sceneText);
  w.attribute(g.get(), root, "scene_hash", m.sceneHash);
  w.attribute(g.get(), root, "nominal_spacing", m.nominalSpacing);
  {
    Hid p = w.group(g.get(), root, "particles");
    const std::string where = root + "/particles";
    std::vector<double> position(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      position[3 * i] = m.x[i];
      position[3 * i + 1] = m.y[i];
      position[3 * i + 2] = m.z[i];
    }
    w.doubles(p.get(), where, "position", position, 3, "m");
    w.doubles(p.get(), where, "area", m.area, 0, "m^2");
  }
  {
    Hid p = w.group(g.get(), root, "memberships");
    const std::string where = root + "/memberships";
    w.ints(p.get(), where, "offset", m.memberOffset, "1");
    w.ints(p.get(), where, "component", m.memberComponent, "1");
    w.doubles(p.get(), where, "fiber", m.fiber, 3, "1");
    w.doubles(p.get(), where, "thickness", m.memberThickness, 0, "m");
  }
  {
    Hid p = w.group(g.get(), root, "cells");
    const std::string where = root + "/cells";
    w.ints(p.get(), where, "offset", m.cellOffset, "1");
    w.ints(p.get(), where, "nodes", m.cellNodes, "1");
    w.ints(p.get(), where, "component", m.cellComponent, "1");
    // The cells once more as an XDMF "Mixed" topology (each cell's type code, then its nodes),
    // so that an .xdmf file can point ParaView and meshio at the cells without a copy: neither
    // can build cells from the CSR pair above.
    std::vector<int> mixed;
    mixed.reserve(m.numCells() + m.cellNodes.size());
    for (std::size_t c = 0; c < m.numCells(); ++c) {
      const int b = m.cellOffset[c], e = m.cellOffset[c + 1];
      mixed.push_back(e - b == 4 ? kXdmfQuadrilateral : kXdmfTriangle);
      mixed.insert(mixed.end(), m.cellNodes.begin() + b, m.cellNodes.begin() + e);
    }
    w.ints(p.get(), where, "xdmf_mixed", mixed, "1");
  }
  {
    Hid p = w.group(g.get(), root, "components");
    const std::string where = root + "/components";
    std::vector<std::string> names, kinds;
    std::vector<double> thickness;
    std::vector<int> material;
    for (const auto& c : m.components) {
      names.push_back(c.name);
      kinds.push_back(c.kind);
      thickness.push_back(c.thickness);
      material.push_back(c.material);
    }
    w.strings(p.get(), where, "name", names);
    w.strings(p.get(), where, "kind", kinds);
    w.doubles(p.get(), where, "thickness", thickness, 0, "m");
    w.ints(p.get(), where, "material", material, "1");
  }
  {
    Hid p = w.group(g.get(), root, "materials");
    const std::string where = root + "/materials";
    std::vector<std::string> names;
    for (const auto& mat : m.materials) names.push_back(mat.name);
    w.strings(p.get(), where, "name", names);
    std::vector<double> values(m.materials.size());
    for (const auto& f : kMaterialFields) {
      for (std::size_t i = 0; i < m.materials.size(); ++i) values[i] = m.materials[i].*f.member;
      w.doubles(p.get(), where, f.name, values, 0, f.units);
    }
    // The material model and failure criterion by type (shiprk/material_model.hpp), and their
    // parameters without a member above, per material i: parameters/i/KEY (a curve as its
    // x0 y0 x1 y1 … pairs), failure_parameters/i/KEY.
    std::vector<std::string> types, failures;
    for (const auto& mat : m.materials) {
      types.push_back(mat.type);
      failures.push_back(mat.failure);
    }
    w.strings(p.get(), where, "type", types);
    w.strings(p.get(), where, "failure_type", failures);
    Hid pp = w.group(p.get(), where, "parameters");
    Hid fp = w.group(p.get(), where, "failure_parameters");
    for (std::size_t i = 0; i < m.materials.size(); ++i) {
      const std::string id = std::to_string(i);
      Hid pi = w.group(pp.get(), where + "/parameters", id);
      const MaterialModel* model = findMaterialModel(m.materials[i].type);
      for (const auto& [key, v] : m.materials[i].parameters) {
        checkLinkName(key, "material parameter");
        std::string unit = "1";  // the key's own unit, as its model describes it
        if (model)
          for (const MaterialKey& k : model->keys())
            if (k.name == key && !k.unit.empty()) unit = k.unit;
        w.doubles(pi.get(), where + "/parameters/" + id, key, v, 0, unit.c_str());
      }
      Hid fi = w.group(fp.get(), where + "/failure_parameters", id);
      for (const auto& [key, v] : m.materials[i].failureParameters) {
        checkLinkName(key, "failure parameter");
        w.doubles(fi.get(), where + "/failure_parameters/" + id, key, std::vector<double>{v}, 0,
                  "1");
      }
    }
  }
  {
    Hid p = w.group(g.get(), root, "sets");
    for (const auto& [name, ids] : m.particleSets) w.ints(p.get(), root + "/sets", name, ids, "1");
  }
}

ParticleModel readModelGroup(const H5Reader& r) {
  ParticleModel m;
  Hid g = r.group(r.file(), "/", "model");
  const std::string root = "/model";
  m.sceneText = r.attrString(g.get(), root, "scene_text");
  m.sceneHash = r.attrString(g.get(), root, "scene_hash");
  m.nominalSpacing = r.attrDouble(g.get(), root, "nominal_spacing");
  {
    Hid p = r.group(g.get(), root, "particles");
    const std::string where = root + "/particles";
    std::size_t n = 0;
    const std::vector<double> position = r.doubles(p.get(), where, "position", 3, &n);
    m.x.resize(n);
    m.y.resize(n);
    m.z.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      m.x[i] = position[3 * i];
      m.y[i] = position[3 * i + 1];
      m.z[i] = position[3 * i + 2];
    }
    m.area = r.doubles(p.get(), where, "area", 0);
  }
  {
    Hid p = r.group(g.get(), root, "memberships");
    const std::string where = root + "/memberships";
    m.memberOffset = r.ints(p.get(), where, "offset");
    m.memberComponent = r.ints(p.get(), where, "component");
    m.fiber = r.doubles(p.get(), where, "fiber", 3);
    m.memberThickness = r.doubles(p.get(), where, "thickness", 0);
  }
  {
    Hid p = r.group(g.get(), root, "cells");
    const std::string where = root + "/cells";
    m.cellOffset = r.ints(p.get(), where, "offset");
    m.cellNodes = r.ints(p.get(), where, "nodes");
    m.cellComponent = r.ints(p.get(), where, "component");
  }
  {
    Hid p = r.group(g.get(), root, "components");
    const std::string where = root + "/components";
    const auto names = r.strings(p.get(), where, "name");
    const auto kinds = r.strings(p.get(), where, "kind");
    const auto thickness = r.doubles(p.get(), where, "thickness", 0);
    const auto material = r.ints(p.get(), where, "material");
    if (kinds.size() != names.size() || thickness.size() != names.size() ||
        material.size() != names.size())
      throw Error(r.path() + ": " + where +
                  ": name, kind, thickness and material differ in length");
    m.components.resize(names.size());
    for (std::size_t c = 0; c < names.size(); ++c)
      m.components[c] = Component{names[c], kinds[c], thickness[c], material[c]};
  }
  {
    Hid p = r.group(g.get(), root, "materials");
    const std::string where = root + "/materials";
    const auto names = r.strings(p.get(), where, "name");
    m.materials.resize(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) m.materials[i].name = names[i];
    for (const auto& f : kMaterialFields) {
      const auto values = r.doubles(p.get(), where, f.name, 0);
      if (values.size() != names.size())
        throw Error(r.path() + ": " + where + "/" + f.name + " has " +
                    std::to_string(values.size()) + " values, expected one per material (" +
                    std::to_string(names.size()) + ")");
      for (std::size_t i = 0; i < names.size(); ++i) m.materials[i].*f.member = values[i];
    }
    // Files before the material registry hold J2 materials with the plastic-strain failure.
    if (r.exists(p.get(), where, "type")) {
      const auto types = r.strings(p.get(), where, "type");
      const auto failures = r.strings(p.get(), where, "failure_type");
      if (types.size() != names.size() || failures.size() != names.size())
        throw Error(r.path() + ": " + where +
                    ": type and failure_type need one entry per material (" +
                    std::to_string(names.size()) + ")");
      for (std::size_t i = 0; i < names.size(); ++i) {
        m.materials[i].type = types[i];
        m.materials[i].failure = failures[i];
      }
      Hid pp = r.group(p.get(), where, "parameters");
      Hid fp = r.group(p.get(), where, "failure_parameters");
      for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string id = std::to_string(i);
        Hid pi = r.group(pp.get(), where + "/parameters", id);
        for (const auto& key : r.linkNames(pi.get(), where + "/parameters/" + id))
          m.materials[i].parameters[key] = r.doubles(pi.get(), where + "/parameters/" + id, key, 0);
        Hid fi = r.group(fp.get(), where + "/failure_parameters", id);
        for (const auto& key : r.linkNames(fi.get(), where + "/failure_parameters/" + id)) {
          const auto v = r.doubles(fi.get(), where + "/failure_parameters/" + id, key, 0);
          if (v.size() != 1)
            throw Error(r.path() + ": " + where + "/failure_parameters/" + id + "/" + key +
                        " has " + std::to_string(v.size()) + " values, expected 1");
          m.materials[i].failureParameters[key] = v[0];
        }
      }
    }
  }
  {
    Hid p = r.group(g.get(), root, "sets");
    for (const auto& name : r.linkNames(p.get(), root + "/sets"))
      m.particleSets[name] = r.ints(p.get(), root + "/sets", name);
  }
  try {
    m.validate();
  } catch (const Error& e) {
    throw Error(r.path() + ": " + e.what());
  }
  return m;
}

/// Renames `tmp` onto `path`, replacing an existing file in one step (POSIX rename).
void commit(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error(path + ": cannot rename " + tmp + " to it: " + ec.message());
  // The rename is durable once the directory is synced; the file's bytes already are
  // (sealFile). A failure here loses no data, so it is not an error.
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  const Fd d(::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (d.get() >= 0) (void)::fsync(d.get());
}

// ---- frames and histories ----------------------------------------------------------------

enum class Extent { kParticles, kMemberships, kCells };

struct FrameField {
  const char* name;
  std::vector<double> Frame::*member;
  Extent extent;
  std::size_t cols;  // 0: one value per item
  const char* units;
};
const FrameField kFrameFields[] = {
    {"displacement", &Frame::displacement, Extent::kParticles, 3, "m"},
    {"velocity", &Frame::velocity, Extent::kParticles, 3, "m/s"},
    {"fiber", &Frame::fiber, Extent::kMemberships, 3, "1"},
    {"plastic_strain_mid", &Frame::plasticStrainMid, Extent::kCells, 0, "1"},
    {"plastic_strain_max", &Frame::plasticStrainMax, Extent::kCells, 0, "1"},
    {"mises_mid", &Frame::misesMid, Extent::kCells, 0, "Pa"},
    {"mises_max", &Frame::misesMax, Extent::kCells, 0, "Pa"},
    {"thickness_strain", &Frame::thicknessStrain, Extent::kCells, 0, "1"},
    {"particle_plastic_strain_max", &Frame::particlePlasticStrainMax, Extent::kParticles, 0, "1"},
};

std::size_t extentSize(const ParticleModel& m, Extent e) {
  switch (e) {
    case Extent::kParticles:
      return m.numParticles();
    case Extent::kMemberships:
      return m.numMemberships();
    case Extent::kCells:
      return m.numCells();
  }
  return 0;
}

struct HistoryField {
  const char* name;
  std::vector<double> History::*member;
  const char* units;
  bool optional = false;  ///< written when filled, read when present (later additions)
};
const HistoryField kHistoryFields[] = {
    {"time", &History::time, "s"},
    {"kinetic_energy", &History::kineticEnergy, "J"},
    {"internal_energy", &History::internalEnergy, "J"},
    {"plastic_dissipation", &History::plasticDissipation, "J"},
    {"external_work", &History::externalWork, "J"},
    {"time_step", &History::timeStep, "s"},
    {"hourglass_energy", &History::hourglassEnergy, "J", true},
    {"rotational_kinetic_energy", &History::rotationalKineticEnergy, "J", true},
    {"load_factor", &History::loadFactor, "1", true},
};

std::string frameName(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu", i);
  return buf;
}

/// Refuses to write an inconsistent model, naming the file it would have gone to.
void validateFor(const std::string& path, const ParticleModel& model) {
  try {
    model.validate();
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
}

}  // namespace

// ---- public API ----------------------------------------------------------------------------

void writeModel(const std::string& path, const ParticleModel& model) {
  validateFor(path, model);
  const std::string tmp = path + ".tmp";
  try {
    H5Writer w(tmp, kModelKind);
    w.header();
    writeModelGroup(w, model);
    w.finish();
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  commit(tmp, path);
}

ParticleModel readModel(const std::string& path) {
  H5Reader r(path);
  return readModelGroup(r);
}

std::string fileKind(const std::string& path) { return checkHeader(path, false); }

struct ResultsWriter::Impl {
  std::string path, tmp;
  std::optional<H5Writer> out;
  std::size_t numParticles = 0, numMemberships = 0, numCells = 0;
  std::size_t frames = 0;
};

ResultsWriter::ResultsWriter(const std::string& path, const ParticleModel& model)
    : impl_(std::make_unique<Impl>()) {
  validateFor(path, model);
  impl_->path = path;
  impl_->tmp = path + ".tmp";
  impl_->numParticles = model.numParticles();
  impl_->numMemberships = model.numMemberships();
  impl_->numCells = model.numCells();
  try {
    impl_->out.emplace(impl_->tmp, kResultsKind);
    impl_->out->header();
    writeModelGroup(*impl_->out, model);
    impl_->out->group(impl_->out->file(), "/", "frames");
  } catch (...) {
    impl_->out.reset();
    std::error_code ec;
    std::filesystem::remove(impl_->tmp, ec);
    throw;
  }
}

ResultsWriter::~ResultsWriter() {
  if (!impl_ || !impl_->out) return;
  impl_->out.reset();  // closes the HDF5 file before it is removed
  std::error_code ec;
  std::filesystem::remove(impl_->tmp, ec);
}

void ResultsWriter::appendFrame(const Frame& frame) {
  if (!impl_->out) throw Error(impl_->path + ": appendFrame after close()");
  H5Writer& w = *impl_->out;
  const std::string name = frameName(impl_->frames);
  const std::string object = "/frames/" + name;
  for (const auto& f : kFrameFields) {
    const std::vector<double>& v = frame.*f.member;
    const std::size_t items = f.extent == Extent::kParticles     ? impl_->numParticles
                              : f.extent == Extent::kMemberships ? impl_->numMemberships
                                                                 : impl_->numCells;
    const std::size_t expected = items * (f.cols ? f.cols : 1);
    if (!v.empty() && v.size() != expected)
      throw Error(impl_->path + ": frame " + std::to_string(impl_->frames) + " field " + f.name +
                  " has " + std::to_string(v.size()) + " values, expected " +
                  std::to_string(expected) + " or none");
  }
  Hid frames(w.check(H5Gopen2(w.file(), "frames", H5P_DEFAULT), "H5Gopen2", "/frames"), H5Gclose);
  Hid g = w.group(frames.get(), "/frames", name);
  w.attribute(g.get(), object, "time", frame.time);
  for (const auto& f : kFrameFields) {
    const std::vector<double>& v = frame.*f.member;
    if (!v.empty()) w.doubles(g.get(), object, f.name, v, f.cols, f.units);
  }
  ++impl_->frames;
}

void ResultsWriter::close(const History& history, const RunInfo& info) {
  if (!impl_->out) throw Error(impl_->path + ": close() called twice");
  H5Writer& w = *impl_->out;
  const std::size_t samples = history.time.size();
  const std::size_t gauges = history.gaugeNames.size();
  for (const auto& f : kHistoryFields)
    if ((history.*f.member).size() != samples && !(f.optional && (history.*f.member).empty()))
      throw Error(impl_->path + ": history " + f.name + " has " +
                  std::to_string((history.*f.member).size()) + " samples, time has " +
                  std::to_string(samples));
  if (history.gaugeParticle.size() != gauges || history.gaugePosition.size() != gauges ||
      history.gaugeDisplacement.size() != gauges || history.gaugeVelocity.size() != gauges)
    throw Error(impl_->path + ": history gauge names, particles, positions, displacements and " +
                "velocities differ in number");
  for (std::size_t k = 0; k < gauges; ++k) {
    checkLinkName(history.gaugeNames[k], "gauge");
    if (history.gaugeDisplacement[k].size() != 3 * samples ||
        history.gaugeVelocity[k].size() != 3 * samples)
      throw Error(impl_->path + ": gauge '" + history.gaugeNames[k] +
                  "' must have 3 displacement and 3 velocity values per sample (" +
                  std::to_string(samples) + " samples)");
  }
  {
    Hid h = w.group(w.file(), "/", "history");
    for (const auto& f : kHistoryFields)
      if (!(f.optional && (history.*f.member).empty()))
        w.doubles(h.get(), "/history", f.name, history.*f.member, 0, f.units);
    Hid gs = w.group(h.get(), "/history", "gauges");
    for (std::size_t k = 0; k < gauges; ++k) {
      const std::string object = "/history/gauges/" + history.gaugeNames[k];
      Hid g = w.group(gs.get(), "/history/gauges", history.gaugeNames[k]);
      w.attribute(g.get(), object, "index", static_cast<int>(k));
      w.attribute(g.get(), object, "particle", history.gaugeParticle[k]);
      w.attribute(g.get(), object, "position", history.gaugePosition[k]);
      w.doubles(g.get(), object, "displacement", history.gaugeDisplacement[k], 3, "m");
      w.doubles(g.get(), object, "velocity", history.gaugeVelocity[k], 3, "m/s");
    }
  }
  {
    Hid r = w.group(w.file(), "/", "run");
    const std::string o = "/run";
    w.attribute(r.get(), o, "version", info.version);
    w.attribute(r.get(), o, "scene_text", info.sceneText);
    w.attribute(r.get(), o, "scene_hash", info.sceneHash);
    w.attribute(r.get(), o, "build_flags", info.buildFlags);
    w.attribute(r.get(), o, "threads", info.threads);
    w.attribute(r.get(), o, "steps", static_cast<std::int64_t>(info.steps));
    w.attribute(r.get(), o, "wall_seconds", info.wallSeconds);
    w.attribute(r.get(), o, "time_step", info.timeStep);
    w.attribute(r.get(), o, "stable_time_step", info.stableTimeStep);
    w.attribute(r.get(), o, "end_time", info.endTime);
    w.attribute(r.get(), o, "status", info.status);
    w.attribute(r.get(), o, "energy_imbalance", info.energyImbalance);
  }
  w.finish();
  impl_->out.reset();
  commit(impl_->tmp, impl_->path);
}

struct ResultsReader::Impl {
  explicit Impl(const std::string& path) : file(path) {}
  H5Reader file;
  ParticleModel model;
  History history;
  RunInfo info;
  std::vector<std::string> frameNames;
  std::vector<double> times;
};

ResultsReader::ResultsReader(const std::string& path) : impl_(std::make_unique<Impl>(path)) {
  const H5Reader& r = impl_->file;
  if (r.kind() != kResultsKind)
    throw Error(path + ": is a '" + r.kind() + "' file, expected '" + kResultsKind +
                "' (a solver output)");
  impl_->model = readModelGroup(r);

  {
    Hid frames = r.group(r.file(), "/", "frames");
    auto names = r.linkNames(frames.get(), "/frames");
    // Names are zero-padded indices; past 999999 frames byte order is not index order.
    std::vector<std::pair<std::size_t, std::string>> numbered;
    for (auto& n : names) {
      std::size_t idx = 0;
      const auto [end, ec] = std::from_chars(n.data(), n.data() + n.size(), idx);
      if (ec != std::errc() || end != n.data() + n.size())
        throw Error(path + ": /frames/" + n + " is not a frame number");
      numbered.emplace_back(idx, std::move(n));
    }
    std::sort(numbered.begin(), numbered.end());
    for (std::size_t i = 0; i < numbered.size(); ++i) {
      if (numbered[i].first != i)
        throw Error(path + ": frames are not numbered 0.." + std::to_string(numbered.size() - 1) +
                    " (frame " + std::to_string(i) + " is missing)");
      const std::string object = "/frames/" + numbered[i].second;
      Hid g(r.check(H5Gopen2(frames.get(), numbered[i].second.c_str(), H5P_DEFAULT), "H5Gopen2",
                    object),
            H5Gclose);
      impl_->times.push_back(r.attrDouble(g.get(), object, "time"));
      impl_->frameNames.push_back(std::move(numbered[i].second));
    }
  }

  {
    History& h = impl_->history;
    Hid g = r.group(r.file(), "/", "history");
    for (const auto& f : kHistoryFields)
      if (!f.optional || r.exists(g.get(), "/history", f.name))
        h.*f.member = r.doubles(g.get(), "/history", f.name, 0);
    for (const auto& f : kHistoryFields)
      if ((h.*f.member).size() != h.time.size() && !(f.optional && (h.*f.member).empty()))
        throw Error(path + ": /history/" + f.name + " and /history/time differ in length");
    Hid gs = r.group(g.get(), "/history", "gauges");
    const auto names = r.linkNames(gs.get(), "/history/gauges");
    const std::size_t count = names.size();
    h.gaugeNames.resize(count);
    h.gaugeParticle.resize(count);
    h.gaugePosition.resize(count);
    h.gaugeDisplacement.resize(count);
    h.gaugeVelocity.resize(count);
    std::vector<bool> seen(count, false);
    for (const auto& name : names) {
      const std::string object = "/history/gauges/" + name;
      Hid gg = r.group(gs.get(), "/history/gauges", name);
      const std::int64_t k = r.attrInt64(gg.get(), object, "index");
      if (k < 0 || k >= static_cast<std::int64_t>(count) || seen[static_cast<std::size_t>(k)])
        throw Error(path + ": " + object + "@index is " + std::to_string(k) +
                    ", expected a distinct index in 0.." + std::to_string(count - 1));
      const auto kk = static_cast<std::size_t>(k);
      seen[kk] = true;
      h.gaugeNames[kk] = name;
      h.gaugeParticle[kk] = static_cast<int>(r.attrInt64(gg.get(), object, "particle"));
      h.gaugePosition[kk] = r.attrVec3(gg.get(), object, "position");
      h.gaugeDisplacement[kk] = r.doubles(gg.get(), object, "displacement", 3);
      h.gaugeVelocity[kk] = r.doubles(gg.get(), object, "velocity", 3);
      if (h.gaugeDisplacement[kk].size() != 3 * h.time.size() ||
          h.gaugeVelocity[kk].size() != 3 * h.time.size())
        throw Error(path + ": " + object + " does not have one sample per /history/time entry");
    }
  }

  {
    RunInfo& in = impl_->info;
    Hid g = r.group(r.file(), "/", "run");
    const std::string o = "/run";
    in.version = r.attrString(g.get(), o, "version");
    in.sceneText = r.attrString(g.get(), o, "scene_text");
    in.sceneHash = r.attrString(g.get(), o, "scene_hash");
    in.buildFlags = r.attrString(g.get(), o, "build_flags");
    in.threads = static_cast<int>(r.attrInt64(g.get(), o, "threads"));
    in.steps = static_cast<long>(r.attrInt64(g.get(), o, "steps"));
    in.wallSeconds = r.attrDouble(g.get(), o, "wall_seconds");
    in.timeStep = r.attrDouble(g.get(), o, "time_step");
    in.stableTimeStep = r.attrDouble(g.get(), o, "stable_time_step");
    in.endTime = r.attrDouble(g.get(), o, "end_time");
    in.status = r.attrString(g.get(), o, "status");
    in.energyImbalance = r.attrDouble(g.get(), o, "energy_imbalance");
  }
}

ResultsReader::~ResultsReader() = default;

const ParticleModel& ResultsReader::model() const { return impl_->model; }
const History& ResultsReader::history() const { return impl_->history; }
const RunInfo& ResultsReader::info() const { return impl_->info; }
std::size_t ResultsReader::numFrames() const { return impl_->frameNames.size(); }
std::vector<double> ResultsReader::frameTimes() const { return impl_->times; }

std::string ResultsReader::frameGroup(std::size_t i) const {
  if (i >= impl_->frameNames.size())
    throw Error(impl_->file.path() + ": frame " + std::to_string(i) + " requested, the file has " +
                std::to_string(impl_->frameNames.size()));
  return "/frames/" + impl_->frameNames[i];
}

std::vector<std::string> ResultsReader::frameDatasets(std::size_t i) const {
  const H5Reader& r = impl_->file;
  const std::string object = frameGroup(i);
  Hid g(r.check(H5Gopen2(r.file(), object.c_str(), H5P_DEFAULT), "H5Gopen2", object), H5Gclose);
  std::vector<std::string> names;
  for (const auto& f : kFrameFields)
    if (r.exists(g.get(), object, f.name)) names.emplace_back(f.name);
  return names;
}

bool ResultsReader::hasXdmfTopology() const {
  const H5Reader& r = impl_->file;
  Hid g(r.check(H5Gopen2(r.file(), "/model/cells", H5P_DEFAULT), "H5Gopen2", "/model/cells"),
        H5Gclose);
  return r.exists(g.get(), "/model/cells", "xdmf_mixed");
}

Frame ResultsReader::frame(std::size_t i) const {
  const H5Reader& r = impl_->file;
  if (i >= impl_->frameNames.size())
    throw Error(r.path() + ": frame " + std::to_string(i) + " requested, the file has " +
                std::to_string(impl_->frameNames.size()));
  const std::string object = "/frames/" + impl_->frameNames[i];
  Hid g(r.check(H5Gopen2(r.file(), object.c_str(), H5P_DEFAULT), "H5Gopen2", object), H5Gclose);
  Frame frame;
  frame.time = impl_->times[i];
  for (const auto& f : kFrameFields) {
    if (!r.exists(g.get(), object, f.name)) continue;
    std::vector<double> v = r.doubles(g.get(), object, f.name, f.cols);
    const std::size_t expected = extentSize(impl_->model, f.extent) * (f.cols ? f.cols : 1);
    if (v.size() != expected)
      throw Error(r.path() + ": " + object + "/" + f.name + " has " + std::to_string(v.size()) +
                  " values, the model needs " + std::to_string(expected));
    frame.*f.member = std::move(v);
  }
  return frame;
}

void ResultsReader::verify() const {
  (void)checkHeader(impl_->file.path(), true);  // the file may have changed since it was opened
  for (std::size_t i = 0; i < numFrames(); ++i) (void)frame(i);
}

// ---- records: checkpoints and the frames of a run in progress ------------------------------

std::uint64_t bytesWritten() { return gBytesWritten; }

struct RecordWriter::Impl {
  std::string path, tmp;
  std::optional<H5Writer> out;
};

namespace {

#ifdef H5_HAVE_PARALLEL
/// Rank 0's string on every rank of `comm` (attributes must be the same on every rank).
std::string fromFirstRank(int comm, const std::string& mine) {
  const MPI_Comm c = MPI_Comm_f2c(comm);
  long long n = static_cast<long long>(mine.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, c);
  std::string out = mine;
  out.resize(static_cast<std::size_t>(n));
  if (n > 0) MPI_Bcast(out.data(), static_cast<int>(n), MPI_CHAR, 0, c);
  return out;
}
#endif

}  // namespace

bool RecordWriter::parallelAvailable() {
#ifdef H5_HAVE_PARALLEL
  return true;
#else
  return false;
#endif
}

RecordWriter::RecordWriter(const std::string& path, const std::string& content)
    : RecordWriter(path, content, -1) {}

RecordWriter::RecordWriter(const std::string& path, const std::string& content, int mpiComm)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->tmp = path + ".tmp";
  try {
    impl_->out.emplace(impl_->tmp, kCheckpointKind, mpiComm);
    impl_->out->header();
    impl_->out->attribute(impl_->out->file(), "/", "content", content);
  } catch (...) {
    impl_->out.reset();
    std::error_code ec;
    std::filesystem::remove(impl_->tmp, ec);
    throw;
  }
}

RecordWriter::~RecordWriter() {
  if (!impl_ || !impl_->out) return;
  const bool first = impl_->out->first();
  impl_->out.reset();
  std::error_code ec;
  if (first) std::filesystem::remove(impl_->tmp, ec);
}

void RecordWriter::doubles(const std::string& name, const void* data, std::size_t count) {
  if (!impl_->out) throw Error(impl_->path + ": write after commit()");
  checkLinkName(name, "record entry");
  impl_->out->doubles(impl_->out->file(), "/", name, static_cast<const double*>(data), count, 0,
                      "1");
}

void RecordWriter::rows(const std::string& name, const double* mine, std::size_t offset,
                        std::size_t count, std::size_t total) {
  if (!impl_->out) throw Error(impl_->path + ": write after commit()");
  checkLinkName(name, "record entry");
  if (impl_->out->communicator() < 0 && (offset != 0 || count != total))
    throw Error(impl_->path + ": " + name + ": a record of one process is written whole");
  impl_->out->rows(impl_->out->file(), "/", name, mine, offset, count, total, "1");
}

void RecordWriter::integers(const std::string& name, const std::vector<std::int64_t>& v) {
  if (!impl_->out) throw Error(impl_->path + ": write after commit()");
  checkLinkName(name, "record entry");
  impl_->out->int64s(impl_->out->file(), "/", name, v.data(), v.size(), "1");
}

void RecordWriter::text(const std::string& name, const std::string& value) {
  if (!impl_->out) throw Error(impl_->path + ": write after commit()");
#ifdef H5_HAVE_PARALLEL
  if (const int c = impl_->out->communicator(); c >= 0) {
    impl_->out->attribute(impl_->out->file(), "/", name.c_str(), fromFirstRank(c, value));
    return;
  }
#endif
  impl_->out->attribute(impl_->out->file(), "/", name.c_str(), value);
}

void RecordWriter::commit() {
  if (!impl_->out) throw Error(impl_->path + ": commit() called twice");
  const int comm = impl_->out->communicator();
  const bool first = impl_->out->first();
  std::string failed;
  try {
    impl_->out->finish();  // collective close; rank 0 seals
    impl_->out.reset();
    if (first) shiprk::commit(impl_->tmp, impl_->path);  // the file-level commit, not this member
  } catch (const Error& e) {
    if (comm < 0) throw;
    failed = e.what();
  }
#ifdef H5_HAVE_PARALLEL
  // Every rank returns or throws the same: rank 0's outcome.
  if (comm >= 0) failed = fromFirstRank(comm, first ? failed : std::string());
#endif
  if (!failed.empty()) {
    impl_->out.reset();
    throw Error(failed);
  }
}

struct RecordReader::Impl {
  explicit Impl(const std::string& path) : file(path) {}
  H5Reader file;
  std::string content;
};

RecordReader::RecordReader(const std::string& path) : impl_(std::make_unique<Impl>(path)) {
  const H5Reader& r = impl_->file;
  if (r.kind() != kCheckpointKind)
    throw Error(path + ": is a '" + r.kind() + "' file, expected '" + kCheckpointKind + "'");
  impl_->content = r.attrString(r.file(), "/", "content");
}

RecordReader::~RecordReader() = default;

const std::string& RecordReader::content() const { return impl_->content; }

bool RecordReader::has(const std::string& name) const {
  return impl_->file.exists(impl_->file.file(), "/", name);
}

void RecordReader::doubles(const std::string& name, void* out, std::size_t count) const {
  impl_->file.doublesInto(impl_->file.file(), "/", name, out, count);
}

std::vector<double> RecordReader::doubles(const std::string& name) const {
  return impl_->file.doubles(impl_->file.file(), "/", name, 0);
}

std::vector<std::int64_t> RecordReader::integers(const std::string& name) const {
  return impl_->file.int64s(impl_->file.file(), "/", name);
}

std::string RecordReader::text(const std::string& name) const {
  return impl_->file.attrString(impl_->file.file(), "/", name.c_str());
}

void writeFrameFile(const std::string& path, const Frame& frame) {
  RecordWriter w(path, "frame");
  w.doubles("time", &frame.time, 1);
  for (const auto& f : kFrameFields) {
    const std::vector<double>& v = frame.*f.member;
    if (!v.empty()) w.doubles(f.name, v.data(), v.size());
  }
  w.commit();
}

Frame readFrameFile(const std::string& path) {
  RecordReader r(path);
  if (r.content() != "frame")
    throw Error(path + ": holds a '" + r.content() + "' record, expected a frame");
  Frame frame;
  r.doubles("time", &frame.time, 1);
  for (const auto& f : kFrameFields)
    if (r.has(f.name)) frame.*f.member = r.doubles(f.name);
  return frame;
}

}  // namespace shiprk
