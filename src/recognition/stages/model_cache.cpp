// Prepared-model files: savePreparedModel() / loadPreparedModel() and the parameter record.
//
// Layout (little-endian as written by this machine; a file from a machine of the other byte
// order fails the magic check): "PCLSPINRECMODEL\n", u32 format version, the library version,
// the source and the parameter record, the model (d, surface, notes, levels with their samples
// and comparison images), and a trailer of a checksum (FNV-1a 64 in four lanes, checksum())
// of every byte before it.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string_view>
#include <vector>

#include "pcl_spinrec/core/stages.h"
#include "pcl_spinrec/version.h"

#if __has_include(<sys/mman.h>) && __has_include(<unistd.h>) && __has_include(<fcntl.h>)
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#define PCL_SPINREC_HAVE_MMAP 1
#endif

namespace pcl_spinrec {

namespace {

constexpr char kMagic[] = "PCLSPINRECMODEL\n";  // 16 bytes without the terminator
constexpr std::uint32_t kFormatVersion = 2;     // 2: the checksum in four lanes

std::string number(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

class Writer {
 public:
  void bytes(const void* p, std::size_t n) {
    if (n == 0) return;
    const auto* c = static_cast<const char*>(p);
    buf_.insert(buf_.end(), c, c + n);
  }
  template <typename T>
  void pod(const T& v) {
    bytes(&v, sizeof v);
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    bytes(s.data(), s.size());
  }
  void vec3s(const std::vector<Eigen::Vector3f>& v) {
    pod<std::uint64_t>(v.size());
    bytes(v.data(), v.size() * 3 * sizeof(float));
  }
  void ints(const std::vector<int>& v) {
    pod<std::uint64_t>(v.size());
    bytes(v.data(), v.size() * sizeof(int));
  }
  void matrix(const ImageMatrix& m) {
    pod<std::int64_t>(m.rows());
    pod<std::int64_t>(m.cols());
    bytes(m.data(), static_cast<std::size_t>(m.size()) * sizeof(float));
  }
  const std::vector<char>& data() const { return buf_; }

 private:
  std::vector<char> buf_;
};

/// The bytes of a file, read at once: mapped with its pages populated in one call where POSIX
/// mmap is there (a copy into fresh heap pages costs a page fault for each 4 KiB, several
/// microseconds apiece in a virtual machine), read into a buffer otherwise.
class FileBytes {
 public:
  explicit FileBytes(const std::string& path) {
#ifdef PCL_SPINREC_HAVE_MMAP
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0) return;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && st.st_size > 0) {
      int flags = MAP_PRIVATE;
#ifdef MAP_POPULATE
      flags |= MAP_POPULATE;
#endif
      void* p = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, flags, fd, 0);
      if (p != MAP_FAILED) {
        map_ = p;
        size_ = static_cast<std::size_t>(st.st_size);
      }
    }
    opened_ = true;
    ::close(fd);
    if (map_) return;
    opened_ = false;  // not mappable (size 0, a pipe): read it below
#endif
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) return;
    opened_ = true;
    buffer_.resize(static_cast<std::size_t>(std::max<std::streamoff>(in.tellg(), 0)));
    in.seekg(0);
    read_ok_ =
        static_cast<bool>(in.read(buffer_.data(), static_cast<std::streamsize>(buffer_.size())));
    size_ = buffer_.size();
  }
  ~FileBytes() {
#ifdef PCL_SPINREC_HAVE_MMAP
    if (map_) ::munmap(map_, size_);
#endif
  }
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;

  bool opened() const { return opened_; }
  bool readOk() const { return map_ != nullptr || read_ok_; }
  std::string_view view() const {
    return map_ ? std::string_view(static_cast<const char*>(map_), size_)
                : std::string_view(buffer_.data(), buffer_.size());
  }

 private:
  void* map_ = nullptr;
  std::size_t size_ = 0;
  std::vector<char> buffer_;
  bool opened_ = false, read_ok_ = false;
};

class Reader {
 public:
  Reader(const char* p, std::size_t n) : p_(p), n_(n) {}
  bool bytes(void* out, std::size_t n) {
    if (n > n_ - pos_) return ok_ = false;
    if (n == 0) return true;  // (an empty vector's data() may be null: no memcpy)
    std::memcpy(out, p_ + pos_, n);
    pos_ += n;
    return true;
  }
  template <typename T>
  bool pod(T& v) {
    return bytes(&v, sizeof v);
  }
  /// A count of elements of `size` bytes that the rest of the file can hold.
  bool count(std::uint64_t& c, std::size_t size) {
    return pod(c) && (c <= (n_ - pos_) / std::max<std::size_t>(size, 1) || (ok_ = false));
  }
  bool str(std::string& s) {
    std::uint64_t c = 0;
    if (!count(c, 1)) return false;
    s.assign(p_ + pos_, c);
    pos_ += c;
    return true;
  }
  bool vec3s(std::vector<Eigen::Vector3f>& v) {
    std::uint64_t c = 0;
    if (!count(c, 3 * sizeof(float))) return false;
    v.resize(c);
    static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "packed Vector3f");
    return bytes(v.data(), c * 3 * sizeof(float));
  }
  bool ints(std::vector<int>& v) {
    std::uint64_t c = 0;
    if (!count(c, sizeof(int))) return false;
    v.resize(c);
    return bytes(v.data(), c * sizeof(int));
  }
  bool matrix(ImageMatrix& m) {
    std::int64_t r = 0, c = 0;
    if (!pod(r) || !pod(c) || r < 0 || c < 0 ||
        (c > 0 && static_cast<std::uint64_t>(r) >
                      (n_ - pos_) / sizeof(float) / static_cast<std::uint64_t>(c)))
      return ok_ = false;
    m.resize(r, c);
    return bytes(m.data(), static_cast<std::size_t>(r * c) * sizeof(float));
  }
  bool ok() const { return ok_; }
  std::size_t position() const { return pos_; }

 private:
  const char* p_;
  std::size_t n_, pos_ = 0;
  bool ok_ = true;
};

/// Checksum of the file: FNV-1a 64 over its 8-byte words (the last one zero-padded) in four
/// interleaved lanes (word k goes to lane k mod 4), the four lane hashes then folded the same
/// way. Independent lanes let the multiplications overlap, so that hashing keeps up with
/// reading; a changed word changes its lane's hash and so the result.
std::uint64_t checksum(const char* p, std::size_t n) {
  constexpr std::uint64_t kBasis = 1469598103934665603ull, kPrime = 1099511628211ull;
  std::uint64_t lane[4] = {kBasis, kBasis, kBasis, kBasis};
  const std::size_t words = (n + 7) / 8;
  auto word = [&](std::size_t k) {
    std::uint64_t w = 0;
    std::memcpy(&w, p + 8 * k, std::min<std::size_t>(8, n - 8 * k));
    return w;
  };
  std::size_t k = 0;
  for (; k + 4 <= words && 8 * (k + 4) <= n; k += 4)
    for (int l = 0; l < 4; ++l) lane[l] = (lane[l] ^ word(k + l)) * kPrime;
  for (; k < words; ++k) lane[k % 4] = (lane[k % 4] ^ word(k)) * kPrime;
  std::uint64_t h = kBasis;
  for (const std::uint64_t l : lane) h = (h ^ l) * kPrime;
  return h;
}

void writeSamples(Writer& w, const SurfaceSamples& s) {
  w.vec3s(s.points);
  w.vec3s(s.normals);
  w.ints(s.triangles);
}

bool readSamples(Reader& r, SurfaceSamples& s) {
  return r.vec3s(s.points) && r.vec3s(s.normals) && r.ints(s.triangles) &&
         s.points.size() == s.normals.size();
}

}  // namespace

std::vector<std::pair<std::string, std::string>> modelParameterRecord(
    float d, const PipelineParams& p, const ModelPreparationParams& mp,
    const ExecutionContext& ctx) {
  return {{"sampling_interval", number(d)},
          {"normal_averaging_iterations", std::to_string(p.normal_averaging_iterations)},
          {"normal_averaging_radius_factor", number(p.normal_averaging_radius_factor)},
          {"image_width", std::to_string(p.image_width)},
          {"bin_size_factor", number(p.bin_size_factor)},
          {"support_angle_deg", number(p.support_angle_deg)},
          {"min_support_points", std::to_string(p.min_support_points)},
          {"drop_enclosed_model_samples", p.drop_enclosed_model_samples ? "true" : "false"},
          {"max_planar_fraction", number(p.max_planar_fraction)},
          {"coarse_level", std::to_string(p.coarse_level)},
          {"seed", std::to_string(ctx.seed)},
          {"sparse_model_min_neighbors", std::to_string(mp.sparse_model_min_neighbors)}};
}

bool savePreparedModel(const std::string& path, const PreparedModel& m,
                       const std::vector<std::pair<std::string, std::string>>& record,
                       const std::string& source, std::string* why) {
  Writer w;
  w.bytes(kMagic, 16);
  w.pod(kFormatVersion);
  w.str(PCL_SPINREC_VERSION_STRING);
  w.str(source);
  w.pod<std::uint64_t>(record.size());
  for (const auto& [k, v] : record) {
    w.str(k);
    w.str(v);
  }
  w.pod(m.d);
  w.vec3s(m.mesh.vertices());
  w.vec3s(m.mesh.normals());
  w.pod<std::uint64_t>(m.mesh.triangles().size());
  for (const auto& t : m.mesh.triangles()) w.bytes(t.data(), 3 * sizeof(int));
  w.pod<std::uint8_t>(m.reconstructed);
  w.str(m.note);
  w.pod<std::uint64_t>(m.warnings.size());
  for (const auto& s : m.warnings) w.str(s);
  w.pod<std::uint64_t>(m.enclosed);
  w.bytes(m.center.data(), 3 * sizeof(float));
  w.pod(m.radius);
  w.pod(m.centroid_clearance);
  w.pod(m.seconds_sampling);
  w.pod<std::uint64_t>(m.levels.size());
  for (const auto& l : m.levels) {
    writeSamples(w, l.samples);
    w.pod(l.roughness_deg);
    w.pod<std::uint8_t>(l.roughness_measured);
    w.pod<std::uint8_t>(l.has_images);
    w.matrix(l.fine);
    w.matrix(l.coarse);
    w.ints(l.image_points);
    w.pod(l.seconds);
  }
  const std::uint64_t hash = checksum(w.data().data(), w.data().size());
  w.pod(hash);
  const std::string tmp = path + ".part";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(w.data().data(), static_cast<std::streamsize>(w.data().size()));
    if (!out) {
      if (why) *why = path + ": cannot write the prepared model (" + tmp + ")";
      std::remove(tmp.c_str());
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (why) *why = path + ": cannot move " + tmp + " into place";
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

namespace {

/// The header after the magic: version, library, and (the checksum checked) source and
/// parameter record compared with this run's. An error text, or empty.
std::string readHeader(Reader& r, std::string_view data, std::size_t body,
                       const std::vector<std::pair<std::string, std::string>>& record,
                       const std::string& source) {
  char magic[16];
  std::uint32_t version = 0;
  std::string library;
  r.bytes(magic, 16);
  if (!r.pod(version) || !r.str(library))
    return "truncated (the header is incomplete); delete it and run again to rebuild it";
  if (version != kFormatVersion)
    return "format version " + std::to_string(version) + ", this pcl_spinrec (" +
           PCL_SPINREC_VERSION_STRING + ") reads version " + std::to_string(kFormatVersion) +
           "; delete it and run again to rebuild it";
  if (library != PCL_SPINREC_VERSION_STRING)
    return "written by pcl_spinrec " + library + ", this is " + PCL_SPINREC_VERSION_STRING +
           " (its preparation may differ); delete it and run again to rebuild it";
  std::uint64_t stored_hash = 0;
  std::memcpy(&stored_hash, data.data() + body, sizeof stored_hash);
  if (checksum(data.data(), body) != stored_hash)
    return "damaged or truncated (its checksum does not match); delete it and run again";
  std::string file_source;
  std::uint64_t n = 0;
  if (!r.str(file_source) || !r.count(n, 16)) return "damaged (header)";
  if (file_source != source)
    return "prepared from " + file_source + ", not from " + source +
           "; use another --model-cache directory or delete the file";
  std::vector<std::pair<std::string, std::string>> stored(n);
  for (auto& [k, v] : stored)
    if (!r.str(k) || !r.str(v)) return "damaged (parameter record)";
  for (const auto& [k, v] : record) {
    std::string have = "(not recorded)";
    for (const auto& [sk, sv] : stored)
      if (sk == k) have = sv;
    if (have != v)
      return "built with " + k + " = " + have + ", this run has " + k + " = " + v +
             "; delete the file or use another --model-cache directory to rebuild it";
  }
  return {};
}

/// d, the reconstructed surface, the notes and the summary of `out`. An error text, or empty.
std::string readSurfaceAndSummary(Reader& r, PreparedModel& out) {
  std::vector<Eigen::Vector3f> vertices, normals;
  std::uint64_t nt = 0;
  if (!r.pod(out.d) || !r.vec3s(vertices) || !r.vec3s(normals) || !r.count(nt, 12))
    return "damaged (surface)";
  std::vector<Eigen::Vector3i> triangles(nt);
  for (auto& t : triangles) r.bytes(t.data(), 3 * sizeof(int));
  for (const auto& t : triangles)
    if ((t.array() < 0).any() || (t.array() >= static_cast<int>(vertices.size())).any())
      return "damaged (a triangle index outside the vertices)";
  if (!vertices.empty()) {
    out.mesh = TriangleMesh(std::move(vertices), std::move(triangles));
    if (!normals.empty() && !out.mesh.setNormals(std::move(normals)))
      return "damaged (surface normals)";
  }
  std::uint8_t flag = 0;
  std::uint64_t warnings = 0;
  if (!r.pod(flag) || !r.str(out.note) || !r.count(warnings, 8)) return "damaged (notes)";
  out.reconstructed = flag != 0;
  out.warnings.resize(warnings);
  for (auto& s : out.warnings) r.str(s);
  std::uint64_t enclosed = 0;
  if (!r.pod(enclosed) || !r.bytes(out.center.data(), 3 * sizeof(float)) || !r.pod(out.radius) ||
      !r.pod(out.centroid_clearance) || !r.pod(out.seconds_sampling))
    return "damaged (model summary)";
  out.enclosed = enclosed;
  return {};
}

/// The levels of `out` (samples, roughness, images). An error text, or empty.
std::string readLevels(Reader& r, PreparedModel& out) {
  std::uint64_t levels = 0;
  if (!r.count(levels, 16)) return "damaged (model summary)";
  out.levels.resize(levels);
  for (auto& l : out.levels) {
    std::uint8_t measured = 0, images = 0;
    if (!readSamples(r, l.samples) || !r.pod(l.roughness_deg) || !r.pod(measured) ||
        !r.pod(images) || !r.matrix(l.fine) || !r.matrix(l.coarse) || !r.ints(l.image_points) ||
        !r.pod(l.seconds))
      return "damaged (a level's samples or images)";
    l.roughness_measured = measured != 0;
    l.has_images = images != 0;
    if (l.has_images && static_cast<std::size_t>(l.fine.rows()) != l.image_points.size())
      return "damaged (image rows do not match their samples)";
    for (int i : l.image_points)
      if (i < 0 || static_cast<std::size_t>(i) >= l.samples.size())
        return "damaged (an image of a sample that is not there)";
  }
  return {};
}

}  // namespace

bool loadPreparedModel(const std::string& path,
                       const std::vector<std::pair<std::string, std::string>>& record,
                       const std::string& source, PreparedModel& m, std::string* why) {
  auto fail = [&](const std::string& what) {
    if (why) *why = path + ": " + what;
    return false;
  };
  const FileBytes file(path);
  if (!file.opened()) return fail("cannot open the prepared-model file");
  if (!file.readOk()) return fail("cannot read the prepared-model file");
  const std::string_view data = file.view();
  if (data.size() < 16 + sizeof(std::uint64_t) || data.compare(0, 16, kMagic) != 0)
    return fail("not a pcl_spinrec prepared-model file");
  const std::size_t body = data.size() - sizeof(std::uint64_t);
  Reader r(data.data(), body);
  PreparedModel out;
  std::string error = readHeader(r, data, body, record, source);
  if (error.empty()) error = readSurfaceAndSummary(r, out);
  if (error.empty()) error = readLevels(r, out);
  if (!error.empty()) return fail(error);
  if (!r.ok() || r.position() != body || out.levels.empty())
    return fail("damaged (its length does not match its contents)");
  m = std::move(out);
  return true;
}

}  // namespace pcl_spinrec
