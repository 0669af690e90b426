// Reading and writing meshes: fast parsers over the file's bytes, CGAL's IO behind them, and
// the checks CGAL's readers leave out.
//
// Reading maps the file (or reads it whole when mmap fails) and parses the bytes: numbers
// with fast_float, integers with std::from_chars, faces into one flat FaceList, STL corners
// merged through a hash table. A fast parser takes the common dialect of its format and gives
// up (nullopt) on anything else; CGAL's reader then reads the same bytes, after the same
// checks as always. So what the fast parsers take they read exactly as CGAL's readers read it
// (each says which CGAL code it follows), and every other file, malformed ones included, gets
// CGAL's verdict and rdmesh's messages as before. tests/unit/test_io.cpp holds them to that
// on seeds and random edits of them. A malformed file is thus parsed twice, which costs only
// on large broken files.
//
// CGAL's readers trust their input. The OFF reader resizes its containers to the counts in the
// header and each face to the corner count on its line, and reads a colored line's color at
// positions it does not check; the PLY reader resizes a list to the count it reads, silently
// drops properties of unknown type (every later value is then read misaligned) and
// dereferences a null pointer when a coordinate has an unexpected type; the STL reader picks
// ASCII or binary from the first word and falls back to the other encoding on failure. So each
// format is checked here before CGAL sees it: counts are bounded by what the file size can
// hold, a colored OFF file is walked once as CGAL's scanner walks it, and a PLY file is walked
// once without allocating. After these checks,
// the allocations CGAL makes are bounded by a small multiple of the file size.
//
// Writers go through a temporary file in the target's directory and a rename, so a failure
// never leaves a partial file and never touches an existing target.

#include "rdmesh/io.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>
#include <fast_float/fast_float.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "io_readers.h"
#include "rdmesh/errors.h"

namespace rdmesh {
namespace {

namespace fs = std::filesystem;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

constexpr std::array<const char*, 4> kSupportedExtensions = {".off", ".obj", ".ply", ".stl"};

std::string lower_extension(const std::string& path) { return lowercase_extension(path); }

std::string supported_extensions_list() {
  std::string list;
  for (const char* ext : kSupportedExtensions) {
    if (!list.empty()) list += ", ";
    list += ext;
  }
  return list;
}

std::string unsupported_extension_problem(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  return (ext.empty() ? std::string("the file name has no extension")
                      : "unsupported extension '" + ext + "'") +
         " (supported: " + supported_extensions_list() + ")";
}

[[noreturn]] void fail_read(const std::string& path, const std::string& problem) {
  throw IoError("cannot read '" + path + "': " + problem);
}

[[noreturn]] void fail_write(const std::string& path, const std::string& problem) {
  throw IoError("cannot write '" + path + "': " + problem);
}

// ---------------------------------------------------------------------------------------
// The file's bytes: mapped read-only, or read whole into a buffer when mmap fails (a file
// system without mmap, or the tests asking for it).

class FileBytes {
 public:
  FileBytes(const std::string& path, bool memory_map) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
      fail_read(path, std::string("the file cannot be opened (") + std::strerror(errno) + ")");
    struct stat st {};
    if (::fstat(fd, &st) != 0 || st.st_size < 0) {
      const int error = errno;
      ::close(fd);
      fail_read(path, std::string("the file cannot be opened (") + std::strerror(error) + ")");
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (memory_map && size_ > 0) {
      int flags = MAP_PRIVATE;
#ifdef MAP_POPULATE
      flags |= MAP_POPULATE;  // one system call instead of a page fault per 4 KiB
#endif
      void* map = ::mmap(nullptr, size_, PROT_READ, flags, fd, 0);
      if (map != MAP_FAILED) {
        ::madvise(map, size_, MADV_SEQUENTIAL);
        map_ = map;
        data_ = static_cast<const char*>(map);
      }
    }
    if (map_ == nullptr) {
      buffer_.resize(size_);
      std::size_t done = 0;
      while (done < size_) {
        const ssize_t n = ::read(fd, buffer_.data() + done, size_ - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        done += static_cast<std::size_t>(n);
      }
      buffer_.resize(done);
      size_ = done;
      data_ = buffer_.data();
    }
    ::close(fd);
  }
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  ~FileBytes() {
    if (map_ != nullptr) ::munmap(map_, size_);
  }
  std::string_view view() const { return {data_, size_}; }
  std::uintmax_t size() const { return size_; }

 private:
  void* map_ = nullptr;
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  std::string buffer_;
};

// An istream over bytes in memory, for CGAL's readers and the header checks: no copy.
class MemoryBuffer : public std::streambuf {
 public:
  explicit MemoryBuffer(std::string_view bytes) {
    char* begin = const_cast<char*>(bytes.data());  // never written: the get area only
    setg(begin, begin, begin + bytes.size());
  }

 protected:
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override {
    if ((which & std::ios_base::in) == 0) return pos_type(off_type(-1));
    char* base = dir == std::ios_base::beg ? eback() : dir == std::ios_base::cur ? gptr() : egptr();
    const off_type target = (base - eback()) + off;
    if (target < 0 || target > egptr() - eback()) return pos_type(off_type(-1));
    setg(eback(), eback() + target, egptr());
    return pos_type(target);
  }
  pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
    return seekoff(off_type(pos), std::ios_base::beg, which);
  }
};

class MemoryStream : public std::istream {
 public:
  explicit MemoryStream(std::string_view bytes) : std::istream(nullptr), buffer_(bytes) {
    rdbuf(&buffer_);
  }

 private:
  MemoryBuffer buffer_;
};

template <class PointRange, class PolygonRange>
PolygonSoup to_soup(const PointRange& points, const PolygonRange& polygons) {
  PolygonSoup soup;
  soup.points.reserve(points.size());
  for (const auto& p : points) soup.points.push_back({p[0], p[1], p[2]});
  std::vector<std::size_t> corners;
  std::vector<std::size_t> starts;
  starts.reserve(polygons.size() + 1);
  starts.push_back(0);
  for (const auto& polygon : polygons) {
    corners.insert(corners.end(), polygon.begin(), polygon.end());
    starts.push_back(corners.size());
  }
  soup.faces = FaceList(std::move(corners), std::move(starts));
  return soup;
}

// ---------------------------------------------------------------------------------------
// The fast parsers' tokens. Each parser returns nullopt on anything it does not take, and
// the caller then runs CGAL's reader on the same bytes: so a fast parse must give exactly
// what CGAL's reader (and so the istream operators it uses) gives, and otherwise give up.

// std::isspace in the "C" locale, which is what istream skips.
inline bool is_space(char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }
inline bool is_digit(char c) { return c >= '0' && c <= '9'; }

inline const char* skip_spaces(const char* p, const char* end) {
  while (p != end && is_space(*p)) ++p;
  return p;
}

inline const char* token_end(const char* p, const char* end) {
  while (p != end && !is_space(*p)) ++p;
  return p;
}

// A real number as `istream >> T` reads it, from `p`, that ends at a space or `end`.
// istream takes [+-]?(digits[.digits]|.digits)([eE][+-]?digits)? and fails on overflow;
// fast_float rounds as strtod/strtof do (correctly), but also takes "nan", "inf" and
// "infinity" and refuses a leading '+'. So: a '+' is skipped, a number must then start with a
// digit, '.' or '-', and an infinite result is refused. Underflow gives 0 or a subnormal in
// both. False (and `p` unchanged) otherwise.
template <class T>
bool parse_real(const char*& p, const char* end, T& value) {
  const char* s = p;
  if (s != end && *s == '+') {
    ++s;
    if (s == end || !(is_digit(*s) || *s == '.')) return false;
  }
  if (s == end || !(is_digit(*s) || *s == '.' || *s == '-')) return false;
  const auto result = fast_float::from_chars(s, end, value);
  if (result.ec != std::errc() || (result.ptr != end && !is_space(*result.ptr))) return false;
  if (!std::isfinite(value)) return false;
  p = result.ptr;
  return true;
}

// Skips spaces, then parses a real that must end at a space or `end`.
template <class T>
bool next_real(const char*& p, const char* end, T& value) {
  p = skip_spaces(p, end);
  return parse_real(p, end, value);
}

// A decimal integer with an optional '-' (no '+': rare, and left to CGAL), ending at a space
// or `end`, within [min, max].
bool parse_integer(const char*& p, const char* end, std::int64_t min, std::int64_t max,
                   std::int64_t& value) {
  const char* s = p;
  const bool negative = s != end && *s == '-';
  if (negative) ++s;
  std::uint64_t magnitude = 0;
  const auto result = std::from_chars(s, end, magnitude);
  if (result.ec != std::errc() || result.ptr == s ||
      (result.ptr != end && !is_space(*result.ptr)))
    return false;
  if (magnitude > (std::uint64_t{1} << 62)) return false;
  value = negative ? -static_cast<std::int64_t>(magnitude) : static_cast<std::int64_t>(magnitude);
  if (value < min || value > max) return false;
  p = result.ptr;
  return true;
}

// ---------------------------------------------------------------------------------------
// Merging equal points, as CGAL's STL reader does with a std::map<StlPoint, int>: points that
// compare equal by value (so -0 == 0), NaNs equal to each other, get the index of the first
// of them, and indices are handed out in order of first appearance. Here with a hash table
// (open addressing, linear probing) of canonical bit patterns: +0 for both zeros, one NaN.

template <class Coord>
class PointMerger {
  using Bits = std::conditional_t<sizeof(Coord) == 4, std::uint32_t, std::uint64_t>;
  struct Slot {
    std::array<Bits, 3> key;
    std::uint32_t index_plus_one;  // 0: empty
  };

 public:
  // `expected` unique points: the table starts at twice that, rounded up to a power of two.
  explicit PointMerger(std::size_t expected) { rehash(std::bit_ceil(std::max<std::size_t>(16, 2 * expected))); }

  static std::array<Bits, 3> canonical(const std::array<Coord, 3>& c) {
    std::array<Bits, 3> key{};
    for (int k = 0; k < 3; ++k) {
      Coord v = c[k];
      if (v == 0) v = 0;
      if (std::isnan(v)) v = std::numeric_limits<Coord>::quiet_NaN();
      key[k] = std::bit_cast<Bits>(v);
    }
    return key;
  }
  static std::uint64_t hash(const std::array<Bits, 3>& key) {
    auto mix = [](std::uint64_t k) {  // MurmurHash3's finalizer
      k ^= k >> 33;
      k *= 0xff51afd7ed558ccdULL;
      k ^= k >> 33;
      k *= 0xc4ceb9fe1a85ec53ULL;
      k ^= k >> 33;
      return k;
    };
    return mix(mix(std::uint64_t{key[0]} * 0x9E3779B97F4A7C15ULL ^ key[1]) ^ key[2]);
  }
  void prefetch(std::uint64_t h) const { __builtin_prefetch(&slots_[h & mask_]); }

  // The index of the point (appended to `points` when new).
  std::size_t index_of(const std::array<Coord, 3>& c, const std::array<Bits, 3>& key,
                       std::uint64_t h, std::vector<Vec3>& points) {
    for (std::size_t i = h & mask_;; i = (i + 1) & mask_) {
      Slot& s = slots_[i];
      if (s.index_plus_one == 0) {
        s.key = key;
        s.index_plus_one = static_cast<std::uint32_t>(points.size() + 1);
        points.push_back({static_cast<double>(c[0]), static_cast<double>(c[1]),
                          static_cast<double>(c[2])});
        if (points.size() * 10 > slots_.size() * 7) rehash(2 * slots_.size());
        return points.size() - 1;
      }
      if (s.key == key) return s.index_plus_one - 1;
    }
  }

 private:
  void rehash(std::size_t capacity) {
    std::vector<Slot> old(capacity, Slot{{}, 0});
    old.swap(slots_);
    mask_ = capacity - 1;
    for (const Slot& s : old) {
      if (s.index_plus_one == 0) continue;
      std::size_t i = hash(s.key) & mask_;
      while (slots_[i].index_plus_one != 0) i = (i + 1) & mask_;
      slots_[i] = s;
    }
  }

  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

PolygonSoup triangle_soup(std::vector<Vec3> points, std::vector<std::size_t> corners) {
  std::vector<std::size_t> starts(corners.size() / 3 + 1);
  for (std::size_t f = 0; f < starts.size(); ++f) starts[f] = 3 * f;
  PolygonSoup soup;
  soup.points = std::move(points);
  soup.faces = FaceList(std::move(corners), std::move(starts));
  return soup;
}

// ---------------------------------------------------------------------------------------
// OFF: containers that refuse to grow beyond what the file can hold.

// Thrown through CGAL's reader when a count cannot fit in the file.
struct CountExceedsFile {
  std::size_t count;
  const char* what;
};

// The bytes of the file not yet claimed by an element. Each element claims the fewest bytes it
// can take in an OFF file, ASCII or binary, so a real file never runs out of budget.
class ByteBudget {
 public:
  explicit ByteBudget(std::uintmax_t bytes) : bytes_left_(bytes) {}
  void claim(std::size_t count, std::size_t min_bytes_each, const char* what) {
    if (count > bytes_left_ / min_bytes_each) throw CountExceedsFile{count, what};
    bytes_left_ -= count * min_bytes_each;
  }

 private:
  std::uintmax_t bytes_left_;
};

// A vertex takes at least "0 0 0\n" (binary: three 4-byte floats); a face at least its corner
// count and a line end ("3\n"; binary: a 4-byte count), plus " 0" per corner (binary: 4 bytes).
constexpr std::size_t kOffMinBytesPerVertex = 6;
constexpr std::size_t kOffMinBytesPerFace = 2;
constexpr std::size_t kOffMinBytesPerCorner = 2;

// CGAL's OFF reader calls `resize` on these; deriving from std::vector keeps every other
// operation CGAL needs, and CGAL detects and calls the shadowing `resize`.
class OffPoints : public std::vector<Point> {
 public:
  explicit OffPoints(ByteBudget& budget) : budget_(&budget) {}
  void resize(std::size_t n) {
    if (n > size()) budget_->claim(n - size(), kOffMinBytesPerVertex, "vertices");
    std::vector<Point>::resize(n);
  }

 private:
  ByteBudget* budget_;
};

class OffPolygon : public std::vector<std::size_t> {
 public:
  void resize(std::size_t n) {
    if (budget_ != nullptr && n > size())
      budget_->claim(n - size(), kOffMinBytesPerCorner, "corners in one face");
    std::vector<std::size_t>::resize(n);
  }
  void set_budget(ByteBudget* budget) { budget_ = budget; }

 private:
  ByteBudget* budget_ = nullptr;
};

class OffPolygons : public std::vector<OffPolygon> {
 public:
  explicit OffPolygons(ByteBudget& budget) : budget_(&budget) {}
  void resize(std::size_t n) {
    const std::size_t old_size = size();
    if (n > old_size) budget_->claim(n - old_size, kOffMinBytesPerFace, "faces");
    std::vector<OffPolygon>::resize(n);
    for (std::size_t i = old_size; i < n; ++i) (*this)[i].set_budget(budget_);
  }

 private:
  ByteBudget* budget_;
};

// CGAL's OFF header parser doubles the edge count in an int (File_header_OFF_impl.h), which
// is undefined behaviour for a huge count, before any data is read. So the header's counts are
// read first, the way CGAL reads them, and each must fit in the file: a vertex, a face and an
// edge (at most one per corner) all take at least a byte.
void check_off_header(std::istream& is, const std::string& path, std::uintmax_t file_size) {
  char c = 0;
  while ((is >> c) && c == '#') is >> CGAL::skip_until_EOL;
  if (!is) return;  // CGAL's reader reports it
  std::string keyword(1, c);
  while (is.get(c) && std::isalnum(static_cast<unsigned char>(c))) keyword += c;
  if (keyword.size() < 3 || keyword.compare(keyword.size() - 3, 3, "OFF") != 0) return;
  const bool n_dimensional = keyword.size() >= 4 && keyword[keyword.size() - 4] == 'n';
  std::vector<const char*> names = {"vertices", "faces", "edges"};
  if (n_dimensional) names.insert(names.begin(), "dimensions");
  std::vector<long long> counts;
  is >> CGAL::skip_comment_OFF >> c;
  if (std::isdigit(static_cast<unsigned char>(c))) {
    is.putback(c);
    long long n = 0;
    while (counts.size() < names.size() && is >> n) counts.push_back(n);
  } else {
    std::string word(1, c);
    while (is.get(c) && std::isalnum(static_cast<unsigned char>(c))) word += c;
    // Binary OFF follows each face with its color count (Geomview's format, which CGAL's
    // writer follows too), but CGAL's polygon-soup reader does not skip it and so takes it
    // for the next face's corner count.
    if (word == "BINARY")
      fail_read(path,
                "binary OFF is not supported (CGAL 5.5's reader misreads its faces); use ASCII "
                "OFF, PLY or STL");
    return;
  }
  for (std::size_t k = 0; k < counts.size(); ++k) {
    if (counts[k] < 0)
      fail_read(path, "corrupt OFF file: its header claims " + std::to_string(counts[k]) + " " +
                          names[k]);
    if (static_cast<std::uintmax_t>(counts[k]) > file_size)
      fail_read(path, "corrupt or truncated OFF file: it claims " + std::to_string(counts[k]) +
                          " " + names[k] + ", more than its " + std::to_string(file_size) +
                          " bytes can hold");
  }
}


// Skips white space and comment lines as CGAL's skip_comment_OFF does; false at the end.
bool skip_off_comments(const char*& p, const char* end) {
  for (;;) {
    p = skip_spaces(p, end);
    if (p == end) return false;
    if (*p != '#') return true;
    const void* eol = std::memchr(p, '\n', static_cast<std::size_t>(end - p));
    p = eol == nullptr ? end : static_cast<const char*>(eol) + 1;
  }
}

// One line of an OFF body as File_scanner_OFF reads it (getline, then cut at '#'): `p` moves
// past the line, [line, content_end) is what precedes the comment, `at_end` says the line had
// no '\n' (std::getline then sets eofbit).
struct OffLine {
  const char* content_end;
  bool at_end;
};
OffLine next_off_line(const char*& p, const char* end) {
  const void* eol = std::memchr(p, '\n', static_cast<std::size_t>(end - p));
  const char* line_end = eol == nullptr ? end : static_cast<const char*>(eol);
  const void* hash = std::memchr(p, '#', static_cast<std::size_t>(line_end - p));
  OffLine line{hash == nullptr ? line_end : static_cast<const char*>(hash), eol == nullptr};
  return line;
}

// ASCII "OFF" or "COFF" (no normals, texture, homogeneous or n-dimensional coordinates), each
// vertex line starting with three plain numbers and each face line with its corner count and
// indices as plain integers; colors are skipped (a COFF file has passed check_off_colors, so
// CGAL reads its colors without failing, and it does not keep them). The header is CGAL's own parse. The body follows
// CGAL::IO::internal::read_OFF and File_scanner_OFF: a vertex or face is the next line that is
// not blank or a comment; numbers beyond those used are ignored; a vertex line without '\n'
// (the last line of a file without faces) fails; so does a face count or an index CGAL would
// read differently (see parse_real) or refuse.
std::optional<PolygonSoup> parse_off(std::string_view bytes, std::uintmax_t file_size) {
  MemoryStream is(bytes);
  CGAL::File_header_OFF header(false);
  is >> header;
  if (is.fail() || header.binary() || header.skel() || header.has_textures() ||
      header.has_normals() || header.is_homogeneous() ||
      header.n_dimensional() || header.index_offset() != 0)
    return std::nullopt;
  const std::streamoff body = is.tellg();
  if (body < 0) return std::nullopt;
  const std::size_t n_vertices = header.size_of_vertices();
  const std::size_t n_faces = header.size_of_facets();
  ByteBudget budget(file_size);
  try {
    budget.claim(n_vertices, kOffMinBytesPerVertex, "vertices");
    budget.claim(n_faces, kOffMinBytesPerFace, "faces");
  } catch (const CountExceedsFile&) {
    return std::nullopt;
  }

  const char* p = bytes.data() + body;
  const char* const end = bytes.data() + bytes.size();
  PolygonSoup soup;
  soup.points.resize(n_vertices);
  for (Vec3& v : soup.points) {
    if (!skip_off_comments(p, end)) return std::nullopt;
    const OffLine line = next_off_line(p, end);
    if (line.at_end) return std::nullopt;
    if (!next_real(p, line.content_end, v.x) || !next_real(p, line.content_end, v.y) ||
        !next_real(p, line.content_end, v.z))
      return std::nullopt;
    p = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p))) + 1;
  }

  // A count or an index of up to 15 digits: CGAL reads them as doubles, exact up to 2^53.
  constexpr std::int64_t kMaxExactInteger = 999999999999999;
  std::vector<std::size_t> corners;
  std::vector<std::size_t> starts;
  corners.reserve(3 * n_faces);
  starts.reserve(n_faces + 1);
  starts.push_back(0);
  for (std::size_t f = 0; f < n_faces; ++f) {
    if (!skip_off_comments(p, end)) return std::nullopt;
    const OffLine line = next_off_line(p, end);
    std::int64_t n = 0;
    if (!parse_integer(p, line.content_end, 0, kMaxExactInteger, n)) return std::nullopt;
    try {
      budget.claim(static_cast<std::size_t>(n), kOffMinBytesPerCorner, "corners in one face");
    } catch (const CountExceedsFile&) {
      return std::nullopt;
    }
    for (std::int64_t k = 0; k < n; ++k) {
      std::int64_t index = 0;
      p = skip_spaces(p, line.content_end);
      if (!parse_integer(p, line.content_end, 0, kMaxExactInteger, index) ||
          static_cast<std::uint64_t>(index) >= n_vertices)
        return std::nullopt;
      corners.push_back(static_cast<std::size_t>(index));
    }
    starts.push_back(corners.size());
    if (line.at_end) {
      p = end;
    } else {
      p = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p))) + 1;
    }
  }
  soup.faces = FaceList(std::move(corners), std::move(starts));
  return soup;
}

// ---------------------------------------------------------------------------------------
// OFF with colors or texture coordinates: the lines CGAL's scanner would read out of bounds.
//
// File_scanner_OFF (CGAL 5.5) reads the numbers of a vertex or face line into a vector, then
// takes the color (and texture coordinates) at positions it computes from the header and the
// line's count, without checking them against the count, and converts a colormap index and
// color components to integers without checking their range. Once one vertex (or face) has a
// color, it reads one on every later line. A vertex line with fewer than 3 numbers (past the
// end of the file too), a line whose color is 2 numbers or missing after an earlier line had
// one, a negative colormap index or a component out of range thus reads outside the vector or
// the colormap, or converts out of range: it crashed rdmesh. With texture coordinates and no
// colors (keyword ST...OFF without C), it computes their position from members it never set.
//
// So an ASCII OFF file with C or ST in its keyword is walked once as the scanner walks it
// (lines, '#' comments, numbers read by istream) before either path reads it, and the first
// line that would take the scanner out of bounds is refused, naming the line. The walk stops
// at the first line CGAL refuses cleanly (a missing coordinate or corner, an index out of
// range, ...): CGAL then gives its own verdict, as before. Files that pass are read as plain
// OFF is (colors and texture coordinates are not kept).

// The numbers of one OFF line [p, end) as File_scanner_OFF reads them: `istringstream >>
// double` until the first failure. Plain tokens through parse_real; the whole line through an
// istringstream as soon as one token is not plain (then istream alone decides).
void off_line_numbers(const char* p, const char* end, std::vector<double>& numbers) {
  numbers.clear();
  const char* const begin = p;
  for (;;) {
    p = skip_spaces(p, end);
    if (p == end) return;
    double d = 0;
    if (!parse_real(p, end, d)) break;
    numbers.push_back(d);
  }
  numbers.clear();
  std::istringstream is(std::string(begin, end));
  double d = 0;
  while (is >> d) numbers.push_back(d);
}

std::string number_text(double d) {
  std::array<char, 32> text{};
  const auto result = std::to_chars(text.data(), text.data() + text.size(), d);
  return std::string(text.data(), result.ptr);
}

// A colormap index the scanner can use: static_cast<int> is defined and not negative.
bool is_colormap_index(double d) { return d > -1 && d < 2147483648.0; }

// Color components the scanner can convert to unsigned char: integers are taken as they are,
// others as fractions of 255 (File_scanner_OFF::scan_color).
bool is_color(const double* c) {
  const bool integers = std::floor(c[0]) == c[0] && std::floor(c[1]) == c[1] &&
                        std::floor(c[2]) == c[2];
  const double scale = integers ? 1 : 255;
  return std::all_of(c, c + 3, [&](double x) { return x * scale > -1 && x * scale < 256; });
}

void check_off_colors(std::string_view bytes, const std::string& path) {
  MemoryStream is(bytes);
  CGAL::File_header_OFF header(false);
  is >> header;
  if (is.fail() || header.binary() || !(header.has_colors() || header.has_textures())) return;
  const std::streamoff body = is.tellg();
  if (body < 0) return;
  const std::size_t n_vertices = header.size_of_vertices();
  const std::size_t n_faces = header.size_of_facets();

  const char* const begin = bytes.data();
  const char* const end = begin + bytes.size();
  const char* counted = begin;  // lines counted up to here
  std::size_t line_number = 1;
  auto refuse = [&](const char* line, const std::string& element, const std::string& problem) {
    line_number += static_cast<std::size_t>(std::count(counted, line, '\n'));
    fail_read(path, "corrupt colored OFF file: line " + std::to_string(line_number) + " (" +
                        element + ") " + problem);
  };
  auto check_color = [&](const char* line, const std::string& element,
                         const std::vector<double>& numbers, std::size_t first,
                         std::ptrdiff_t count, const std::string& layout) {
    if (count == 1) {
      if (!is_colormap_index(numbers[first]))
        refuse(line, element,
               "has the colormap index " + number_text(numbers[first]) +
                   ", not an index (0 or more)");
    } else if (first + 2 >= numbers.size()) {
      refuse(line, element,
             "has " + std::to_string(numbers.size()) + " numbers; " + layout);
    } else if (!is_color(&numbers[first])) {
      refuse(line, element,
             "has the color " + number_text(numbers[first]) + " " +
                 number_text(numbers[first + 1]) + " " + number_text(numbers[first + 2]) +
                 ", not a color (integers 0 to 255, or fractions 0 to 1)");
    }
  };

  const char* p = begin + body;
  std::vector<double> numbers;
  const std::size_t h = header.is_homogeneous() ? 1 : 0;
  const bool colors = header.has_colors();
  const std::string color_layout =
      "a color (1 number, a colormap index, or 3 or 4 components; on every line or on none)";
  const std::string vertex_layout =
      "a vertex line holds " + std::to_string(3 + h) + " coordinates" +
      (header.has_normals() ? ", " + std::to_string(3 + h) + " normal coordinates" : "") +
      ", then " + color_layout +
      (header.has_textures() ? ", then " + std::to_string(2 + h) + " texture coordinates" : "");
  bool vertex_colors = false;
  for (std::size_t v = 0; v < n_vertices; ++v) {
    const std::string element = "vertex " + std::to_string(v);
    const bool more = skip_off_comments(p, end);
    const char* const line = p;
    if (!more) refuse(line, element, "is missing: the file ends early");
    if (!colors)
      refuse(line, element,
             "has texture coordinates without colors (an ST...OFF keyword without C), which "
             "CGAL 5.5's reader cannot read");
    const OffLine off_line = next_off_line(p, end);
    off_line_numbers(line, off_line.content_end, numbers);
    // The scanner's color position and count (File_scanner_OFF::scan_vertex).
    const std::size_t first = (3 + h) * (header.has_normals() ? 2 : 1);
    const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(numbers.size()) -
                                 static_cast<std::ptrdiff_t>(first) -
                                 static_cast<std::ptrdiff_t>(header.has_textures() ? 2 + h : 0);
    vertex_colors = vertex_colors || count != 0;
    if (vertex_colors) check_color(line, element, numbers, first, count, vertex_layout);
    if (numbers.size() < 3 + h || off_line.at_end) return;  // CGAL refuses it
    p = off_line.content_end;
    p = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p))) + 1;
  }

  if (!colors) return;  // without vertices, texture coordinates are never read
  bool face_colors = false;
  for (std::size_t f = 0; f < n_faces; ++f) {
    if (!skip_off_comments(p, end)) return;  // CGAL refuses it
    const char* const line = p;
    const OffLine off_line = next_off_line(p, end);
    off_line_numbers(line, off_line.content_end, numbers);
    // CGAL refuses a face without numbers, with a corner count it cannot take, a missing
    // corner or an index out of range, before it reads the color.
    if (numbers.empty() || !(numbers[0] > -1 && numbers[0] < static_cast<double>(numbers.size())))
      return;
    const std::size_t corners = static_cast<std::size_t>(numbers[0]);
    for (std::size_t k = 1; k <= corners; ++k)
      if (!(numbers[k] > -1 && numbers[k] < static_cast<double>(n_vertices))) return;
    const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(numbers.size() - corners - 1);
    face_colors = face_colors || count > 0;
    if (face_colors)
      check_color(line, "face " + std::to_string(f), numbers, corners + 1, count,
                  "a face line holds its corner count, its corners, then " + color_layout);
    if (off_line.at_end) return;
    p = off_line.content_end;
    p = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p))) + 1;
  }
}

PolygonSoup read_off(const FileBytes& file, const std::string& path, bool fast) {
  const std::uintmax_t file_size = file.size();
  {
    MemoryStream header(file.view());
    check_off_header(header, path, file_size);
  }
  check_off_colors(file.view(), path);
  if (fast)
    if (std::optional<PolygonSoup> soup = parse_off(file.view(), file_size)) return std::move(*soup);
  MemoryStream is(file.view());
  ByteBudget budget(file_size);
  OffPoints points(budget);
  OffPolygons polygons(budget);
  bool ok = false;
  try {
    ok = CGAL::IO::read_OFF(is, points, polygons, CGAL::parameters::verbose(false));
  } catch (const CountExceedsFile& e) {
    fail_read(path, "corrupt or truncated OFF file: it claims " + std::to_string(e.count) + " " +
                        e.what + ", more than its " + std::to_string(file_size) +
                        " bytes can hold");
  }
  if (!ok)
    fail_read(path,
              "not a valid OFF file (a bad header, a malformed vertex or face line, a vertex "
              "index out of range, or the file ends early)");
  return to_soup(points, polygons);
}

// ---------------------------------------------------------------------------------------
// OBJ: CGAL grows its containers one element at a time, so no size check is needed.

// The statements CGAL's OBJ reader accepts and ignores besides vt, vn and comments.
bool is_ignored_obj_statement(std::string_view s) {
  static constexpr std::array<std::string_view, 43> kIgnored = {
      "vp",      "bevel",  "lod",      "ctech",      "c_interp", "usemap",   "usemtl", "stech",
      "d_interp", "mtllib", "shadow_obj", "trace_obj", "o",      "g",        "s",      "p",
      "cstype",  "deg",    "step",     "bmat",       "con",      "curv",     "curv2",  "surf",
      "parm",    "trim",   "hole",     "scrv",       "sp",       "end",      "surf_1", "q0_1",
      "q1_1",    "curv2d_1", "surf_2", "q0_2",       "q1_2",     "curv2d_2", "bsp",    "bzp",
      "cdc",     "cdp",    "res"};
  return std::find(kIgnored.begin(), kIgnored.end(), s) != kIgnored.end();
}

// `istream >> int` on [p, end): skips spaces, then [+-]?digits within int's range; the
// digits end wherever a non-digit is. False where the extraction fails.
bool extract_int(const char*& p, const char* end, int& value) {
  const char* s = skip_spaces(p, end);
  const bool negative = s != end && *s == '-';
  if (s != end && (*s == '-' || *s == '+')) ++s;
  const char* digits = s;
  std::int64_t magnitude = 0;
  for (; s != end && is_digit(*s); ++s) {
    magnitude = magnitude * 10 + (*s - '0');
    if (magnitude > std::int64_t{1} << 32) magnitude = std::int64_t{1} << 32;  // saturate
  }
  if (s == digits) return false;
  const std::int64_t v = negative ? -magnitude : magnitude;
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) return false;
  value = static_cast<int>(v);
  p = s;
  return true;
}

// Follows CGAL::IO::internal::read_OBJ line by line: "v" takes three plain numbers (anything
// else after "v" is left to CGAL), "f" reads ints as `iss >> i` does and skips to the next
// ' ' after each (how "v/vt/vn" is read; a tab does not separate), a negative (or zero) index
// counts back from the points read so far, an unknown statement is left to CGAL, and so are
// the failures at the end (no points or faces, an index out of the range CGAL checks).
std::optional<PolygonSoup> parse_obj(std::string_view bytes) {
  const char* p = bytes.data();
  const char* const end = bytes.data() + bytes.size();
  PolygonSoup soup;
  std::vector<std::size_t> corners;
  std::vector<std::size_t> starts{0};
  int mini = 1;
  int maxi = -1;
  while (p != end) {
    const void* eol = std::memchr(p, '\n', static_cast<std::size_t>(end - p));
    const char* line_end = eol == nullptr ? end : static_cast<const char*>(eol);
    const char* q = skip_spaces(p, line_end);
    p = eol == nullptr ? end : line_end + 1;
    if (q == line_end) continue;
    const char* word_end = token_end(q, line_end);
    const std::string_view word(q, static_cast<std::size_t>(word_end - q));
    q = word_end;
    if (word == "v") {
      Vec3 v;
      if (!next_real(q, line_end, v.x) || !next_real(q, line_end, v.y) ||
          !next_real(q, line_end, v.z))
        return std::nullopt;
      soup.points.push_back(v);
    } else if (word == "f") {
      const int n_points = static_cast<int>(soup.points.size());
      int i = 0;
      while (extract_int(q, line_end, i)) {
        if (i < 1) {
          corners.push_back(static_cast<std::size_t>(n_points + i));
          mini = std::min(mini, i);
        } else {
          corners.push_back(static_cast<std::size_t>(i - 1));
          maxi = std::max(maxi, i - 1);
        }
        // iss.ignore(256, ' ')
        for (int k = 0; k < 256 && q != line_end;) {
          ++k;
          if (*q++ == ' ') break;
        }
      }
      starts.push_back(corners.size());
    } else if (word == "vt" || word == "vn" || word.front() == '#' ||
               is_ignored_obj_statement(word)) {
    } else {
      return std::nullopt;
    }
  }
  const int n_points = static_cast<int>(soup.points.size());
  if (soup.points.empty() || starts.size() == 1 || maxi > n_points || mini < -n_points)
    return std::nullopt;
  soup.faces = FaceList(std::move(corners), std::move(starts));
  return soup;
}

PolygonSoup read_obj(const FileBytes& file, const std::string& path, bool fast) {
  if (fast)
    if (std::optional<PolygonSoup> soup = parse_obj(file.view())) return std::move(*soup);
  MemoryStream is(file.view());
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  if (!CGAL::IO::read_OBJ(is, points, polygons, CGAL::parameters::verbose(false)))
    fail_read(path,
              "not a valid OBJ file (an unrecognized line, a malformed vertex, a face index out "
              "of range, or no vertices or no faces)");
  return to_soup(points, polygons);
}

// ---------------------------------------------------------------------------------------
// PLY: parse the header and walk the data once, so that CGAL only sees files whose every
// list fits in the file and whose properties have the types CGAL's reader assumes.

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };
enum class PlyType { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };

std::optional<PlyType> parse_ply_type(const std::string& name) {
  static const std::array<std::pair<const char*, PlyType>, 16> kNames = {{
      {"char", PlyType::Int8},
      {"int8", PlyType::Int8},
      {"uchar", PlyType::Uint8},
      {"uint8", PlyType::Uint8},
      {"short", PlyType::Int16},
      {"int16", PlyType::Int16},
      {"ushort", PlyType::Uint16},
      {"uint16", PlyType::Uint16},
      {"int", PlyType::Int32},
      {"int32", PlyType::Int32},
      {"uint", PlyType::Uint32},
      {"uint32", PlyType::Uint32},
      {"float", PlyType::Float32},
      {"float32", PlyType::Float32},
      {"double", PlyType::Float64},
      {"float64", PlyType::Float64},
  }};
  for (const auto& [n, t] : kNames)
    if (name == n) return t;
  return std::nullopt;
}

std::size_t ply_type_bytes(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::Uint8:
      return 1;
    case PlyType::Int16:
    case PlyType::Uint16:
      return 2;
    case PlyType::Int32:
    case PlyType::Uint32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 0;
}

bool ply_type_is_integer(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }
bool ply_type_is_signed(PlyType t) {
  return t == PlyType::Int8 || t == PlyType::Int16 || t == PlyType::Int32;
}
std::uint64_t ply_type_max(PlyType t) {
  switch (t) {
    case PlyType::Int8:
      return 127;
    case PlyType::Uint8:
      return 255;
    case PlyType::Int16:
      return 32767;
    case PlyType::Uint16:
      return 65535;
    case PlyType::Int32:
      return 2147483647;
    default:
      return 4294967295;
  }
}

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::Uint8;  // lists only
  PlyType type = PlyType::Float32;      // the scalar, or the list items
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;

  // CGAL looks properties up by name and takes the first match.
  const PlyProperty* find(const std::string& property_name) const {
    for (const PlyProperty& p : properties)
      if (p.name == property_name) return &p;
    return nullptr;
  }
  bool has_scalar(const std::string& property_name, PlyType t) const {
    const PlyProperty* p = find(property_name);
    return p != nullptr && !p->is_list && p->type == t;
  }
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
};

// A PLY header is a few hundred bytes; this much without `end_header` is not a PLY header.
constexpr std::size_t kMaxPlyHeaderBytes = 1 << 20;

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream iss(line);
  std::string w;
  while (iss >> w) words.push_back(w);
  return words;
}

bool parse_unsigned(const std::string& s, std::uint64_t& value) {
  std::size_t i = (!s.empty() && s[0] == '+') ? 1 : 0;
  if (i == s.size()) return false;
  value = 0;
  for (; i < s.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
    const std::uint64_t digit = static_cast<std::uint64_t>(s[i] - '0');
    if (value > (std::numeric_limits<std::uint64_t>::max() - digit) / 10) return false;
    value = value * 10 + digit;
  }
  return true;
}

// Mirrors the header parsing of CGAL::IO::internal::PLY_reader::init, but refuses what that
// reader would mishandle (unknown types, a property before any element).
PlyHeader read_ply_header(std::istream& is, const std::string& path) {
  auto fail = [&](std::size_t line_number, const std::string& problem) {
    fail_read(path, "not a valid PLY file: line " + std::to_string(line_number) +
                        " of the header: " + problem);
  };
  PlyHeader header;
  std::size_t consumed = 0;
  std::size_t line_number = 0;
  std::string line;
  for (;;) {
    line.clear();
    char c;
    bool got_line = false;
    while (is.get(c)) {
      got_line = true;
      if (++consumed > kMaxPlyHeaderBytes)
        fail_read(path, "not a valid PLY file: no end_header in the first " +
                            std::to_string(kMaxPlyHeaderBytes) + " bytes");
      if (c == '\n') break;
      line += c;
    }
    if (!got_line) fail_read(path, "not a valid PLY file: the header has no end_header line");
    ++line_number;
    const std::vector<std::string> words = split_words(line);
    if (line_number == 1) {
      if (words.empty() || words[0] != "ply") fail(1, "the file does not start with 'ply'");
      continue;
    }
    if (line_number == 2) {
      if (words.size() < 3 || words[0] != "format") fail(2, "expected 'format <type> <version>'");
      if (words[1] == "ascii")
        header.format = PlyFormat::Ascii;
      else if (words[1] == "binary_little_endian")
        header.format = PlyFormat::BinaryLittleEndian;
      else if (words[1] == "binary_big_endian")
        header.format = PlyFormat::BinaryBigEndian;
      else
        fail(2, "unknown format '" + words[1] + "'");
      continue;
    }
    if (words.empty()) fail(line_number, "blank line");
    const std::string& keyword = words[0];
    if (keyword == "end_header") break;
    if (keyword == "element") {
      PlyElement element;
      if (words.size() < 3 || !parse_unsigned(words[2], element.count))
        fail(line_number, "expected 'element <name> <count>'");
      element.name = words[1];
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) fail(line_number, "a property before any element");
      PlyProperty property;
      if (words.size() >= 2 && words[1] == "list") {
        if (words.size() < 5)
          fail(line_number, "expected 'property list <count type> <type> <name>'");
        const std::optional<PlyType> count_type = parse_ply_type(words[2]);
        const std::optional<PlyType> type = parse_ply_type(words[3]);
        if (!count_type || !ply_type_is_integer(*count_type))
          fail(line_number, "the list count type '" + words[2] + "' is not an integer type");
        if (!type) fail(line_number, "unknown property type '" + words[3] + "'");
        property.is_list = true;
        property.count_type = *count_type;
        property.type = *type;
        property.name = words[4];
      } else {
        if (words.size() < 3) fail(line_number, "expected 'property <type> <name>'");
        const std::optional<PlyType> type = parse_ply_type(words[1]);
        if (!type) fail(line_number, "unknown property type '" + words[1] + "'");
        property.type = *type;
        property.name = words[2];
      }
      header.elements.back().properties.push_back(std::move(property));
    }
    // Other keywords (comment, obj_info, ...) are ignored, as CGAL does.
  }
  return header;
}

// Refuses the property layouts on which CGAL's reader dereferences a null pointer: it reads
// the coordinates as float or double, colors as uchar when it recognizes them, and halfedge
// source/target as uint, without checking the types it finds.
void check_ply_semantics(const PlyHeader& header, const std::string& path) {
  auto fail = [&](const PlyElement& e, const std::string& problem) {
    fail_read(path, "unsupported PLY file: element '" + e.name + "': " + problem);
  };
  auto check_colors = [&](const PlyElement& e) {
    const auto u8 = PlyType::Uint8;
    const bool has_colors = (e.has_scalar("red", u8) || e.has_scalar("r", u8)) &&
                            (e.has_scalar("green", u8) || e.has_scalar("g", u8)) &&
                            (e.has_scalar("blue", u8) || e.has_scalar("b", u8));
    if (!has_colors) return;
    const bool long_names = e.has_scalar("red", u8);
    for (const char* tag : long_names ? std::array<const char*, 3>{"red", "green", "blue"}
                                      : std::array<const char*, 3>{"r", "g", "b"}) {
      const PlyProperty* p = e.find(tag);
      if (p != nullptr && (p->is_list || p->type != u8))
        fail(e, std::string("the color property '") + tag + "' must be uchar like the others");
    }
  };
  for (const PlyElement& e : header.elements) {
    if (e.count > 0 && e.properties.empty()) fail(e, "it has items but no properties");
    if (e.name == "vertex" || e.name == "vertices") {
      for (const char* coordinate : {"x", "y", "z"}) {
        const PlyProperty* p = e.find(coordinate);
        if (p == nullptr) fail(e, std::string("no '") + coordinate + "' property");
        if (p->is_list || (p->type != PlyType::Float32 && p->type != PlyType::Float64))
          fail(e, std::string("the coordinate '") + coordinate + "' must be float or double");
      }
      check_colors(e);
    } else if (e.name == "face" || e.name == "faces") {
      bool has_indices = false;
      for (const char* tag : {"vertex_indices", "vertex_index"}) {
        const PlyProperty* p = e.find(tag);
        has_indices = has_indices || (p != nullptr && p->is_list &&
                                      (p->type == PlyType::Int32 || p->type == PlyType::Uint32));
      }
      if (!has_indices) fail(e, "no 'vertex_indices' list of int or uint");
      check_colors(e);
    } else if (e.name == "halfedge") {
      const bool has_uv =
          e.has_scalar("source", PlyType::Uint32) && e.has_scalar("target", PlyType::Uint32) &&
          e.has_scalar("u", PlyType::Float32) && e.has_scalar("v", PlyType::Float32);
      for (const char* tag : {"source", "target"}) {
        const PlyProperty* p = e.find(tag);
        if (!has_uv && p != nullptr && (p->is_list || p->type != PlyType::Uint32))
          fail(e, std::string("the property '") + tag + "' must be uint");
      }
    }
  }
}

std::string ply_truncated(const PlyElement& e, std::uint64_t item) {
  return "truncated or corrupt PLY file: the data of element '" + e.name + "' (item " +
         std::to_string(item) + " of " + std::to_string(e.count) +
         ") runs past the end of the file";
}

// Walks the binary data: every list must fit in what is left of the file.
void walk_binary_ply(std::istream& is, const PlyHeader& header, std::uint64_t data_bytes,
                     const std::string& path) {
  std::uint64_t left = data_bytes;
  for (const PlyElement& e : header.elements) {
    const bool has_list = std::any_of(e.properties.begin(), e.properties.end(),
                                      [](const PlyProperty& p) { return p.is_list; });
    if (!has_list) {
      std::uint64_t item_bytes = 0;
      for (const PlyProperty& p : e.properties) item_bytes += ply_type_bytes(p.type);
      if (e.count > 0 && e.count > left / item_bytes)
        fail_read(path, "truncated or corrupt PLY file: the header declares " +
                            std::to_string(e.count) + " '" + e.name + "' items of " +
                            std::to_string(item_bytes) + " bytes, but only " +
                            std::to_string(left) + " bytes of data are left");
      left -= e.count * item_bytes;
      is.ignore(static_cast<std::streamsize>(e.count * item_bytes));
      continue;
    }
    for (std::uint64_t item = 0; item < e.count; ++item) {
      for (const PlyProperty& p : e.properties) {
        if (!p.is_list) {
          const std::size_t bytes = ply_type_bytes(p.type);
          if (bytes > left) fail_read(path, ply_truncated(e, item));
          left -= bytes;
          is.ignore(static_cast<std::streamsize>(bytes));
          continue;
        }
        const std::size_t count_bytes = ply_type_bytes(p.count_type);
        std::array<unsigned char, 4> raw{};
        if (count_bytes > left || !is.read(reinterpret_cast<char*>(raw.data()), count_bytes))
          fail_read(path, ply_truncated(e, item));
        left -= count_bytes;
        if (header.format == PlyFormat::BinaryBigEndian)
          std::reverse(raw.begin(), raw.begin() + count_bytes);
        std::uint64_t count = 0;
        for (std::size_t k = 0; k < count_bytes; ++k) count |= std::uint64_t{raw[k]} << (8 * k);
        const bool negative =
            ply_type_is_signed(p.count_type) && (raw[count_bytes - 1] & 0x80) != 0;
        if (negative)
          fail_read(path, "corrupt PLY file: a negative list length in element '" + e.name +
                              "' (item " + std::to_string(item) + ")");
        const std::size_t bytes = ply_type_bytes(p.type);
        if (count > left / bytes) fail_read(path, ply_truncated(e, item));
        left -= count * bytes;
        is.ignore(static_cast<std::streamsize>(count * bytes));
      }
    }
  }
}

// CGAL reads ASCII numbers token by token: integers with operator>>, floats by collecting
// the characters [0-9.eE+-]. A token either reader would stop inside makes every later
// value misaligned (and a coordinate could then be read as a list length), so each token
// must be a whole number of the declared kind.
bool is_ply_integer_token(const std::string& token) {
  std::size_t i = (token[0] == '+' || token[0] == '-') ? 1 : 0;
  if (i == token.size()) return false;
  for (; i < token.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(token[i]))) return false;
  return true;
}

bool is_ply_float_token(const std::string& token) {
  for (char c : token)
    if (!std::isdigit(static_cast<unsigned char>(c)) && c != '.' && c != 'e' && c != 'E' &&
        c != '+' && c != '-')
      return false;
  char* end = nullptr;
  std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size();
}

void walk_ascii_ply(std::istream& is, const PlyHeader& header, const std::string& path) {
  std::string token;
  auto next_token = [&](const PlyElement& e, std::uint64_t item, PlyType type) {
    if (!(is >> token)) fail_read(path, ply_truncated(e, item));
    const bool ok =
        ply_type_is_integer(type) ? is_ply_integer_token(token) : is_ply_float_token(token);
    if (!ok)
      fail_read(path, "not a valid PLY file: '" + token + "' in element '" + e.name + "' (item " +
                          std::to_string(item) + ") is not a number of the declared type");
  };
  for (const PlyElement& e : header.elements) {
    for (std::uint64_t item = 0; item < e.count; ++item) {
      for (const PlyProperty& p : e.properties) {
        if (!p.is_list) {
          next_token(e, item, p.type);
          continue;
        }
        next_token(e, item, p.count_type);
        std::uint64_t count = 0;
        if (token[0] == '-' || !parse_unsigned(token, count) || count > ply_type_max(p.count_type))
          fail_read(path, "corrupt PLY file: the list length '" + token + "' in element '" +
                              e.name + "' (item " + std::to_string(item) +
                              ") is negative or too large for its type");
        for (std::uint64_t k = 0; k < count; ++k) next_token(e, item, p.type);
      }
    }
  }
}


// What the fast PLY parse does with each property: the coordinates and the face's corner
// list CGAL reads (first property of each name, as PLY_element::assign finds it), the rest is
// read and dropped.
enum class PlyRole { Skip, X, Y, Z, Corners };

std::vector<PlyRole> ply_roles(const PlyElement& e) {
  std::vector<PlyRole> roles(e.properties.size(), PlyRole::Skip);
  auto mark = [&](const PlyProperty* p, PlyRole role) {
    if (p != nullptr) roles[static_cast<std::size_t>(p - e.properties.data())] = role;
  };
  if (e.name == "vertex" || e.name == "vertices") {
    mark(e.find("x"), PlyRole::X);
    mark(e.find("y"), PlyRole::Y);
    mark(e.find("z"), PlyRole::Z);
  } else if (e.name == "face" || e.name == "faces") {
    // read_PLY's order: vertex_indices as int, as uint, then vertex_index as int, as uint.
    for (const char* tag : {"vertex_indices", "vertex_index"})
      for (PlyType t : {PlyType::Int32, PlyType::Uint32}) {
        const PlyProperty* p = e.find(tag);
        if (p != nullptr && p->is_list && p->type == t) {
          mark(p, PlyRole::Corners);
          return roles;
        }
      }
  }
  return roles;
}

// The value range of `istream >> T` for the type CGAL reads each PLY integer type with
// (short for the 8- and 16-bit signed types, unsigned short for the unsigned ones).
std::pair<std::int64_t, std::int64_t> ply_ascii_range(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::Int16:
      return {-32768, 32767};
    case PlyType::Uint8:
    case PlyType::Uint16:
      return {0, 65535};
    case PlyType::Int32:
      return {std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()};
    default:
      return {0, std::numeric_limits<std::uint32_t>::max()};
  }
}

// Reads a binary value of type t at p (size checked by the caller) as CGAL does: a
// corner index of int type is sign-extended to size_t, of uint type zero-extended.
template <bool kBigEndian>
struct PlyBinary {
  template <class T>
  static T load(const char* p) {
    std::array<char, sizeof(T)> raw;
    std::memcpy(raw.data(), p, sizeof(T));
    if constexpr (kBigEndian != (std::endian::native == std::endian::big))
      std::reverse(raw.begin(), raw.end());
    return std::bit_cast<T>(raw);
  }
  static double real(PlyType t, const char* p) {
    return t == PlyType::Float32 ? static_cast<double>(load<float>(p)) : load<double>(p);
  }
  static std::int64_t integer(PlyType t, const char* p) {
    switch (t) {
      case PlyType::Int8:
        return load<std::int8_t>(p);
      case PlyType::Uint8:
        return load<std::uint8_t>(p);
      case PlyType::Int16:
        return load<std::int16_t>(p);
      case PlyType::Uint16:
        return load<std::uint16_t>(p);
      case PlyType::Int32:
        return load<std::int32_t>(p);
      default:
        return load<std::uint32_t>(p);
    }
  }
};

// The corner index CGAL stores: std::size_t(Integer), Integer being int32 or uint32.
std::size_t ply_corner(PlyType t, std::int64_t value) {
  return t == PlyType::Int32 ? static_cast<std::size_t>(static_cast<std::int32_t>(value))
                             : static_cast<std::size_t>(static_cast<std::uint32_t>(value));
}

struct PlySoupBuilder {
  PolygonSoup soup;
  std::vector<std::size_t> corners;
  std::vector<std::size_t> starts{0};
};

// The binary data, element after element, every read bounded by the end of the data: a file
// that walk_binary_ply would refuse (or any list CGAL could not read) makes it give up.
template <bool kBigEndian>
std::optional<PolygonSoup> parse_binary_ply(const PlyHeader& header, std::string_view data) {
  using B = PlyBinary<kBigEndian>;
  const char* p = data.data();
  const char* const end = data.data() + data.size();
  PlySoupBuilder out;
  for (const PlyElement& e : header.elements) {
    const std::vector<PlyRole> roles = ply_roles(e);
    const bool is_vertex = std::find(roles.begin(), roles.end(), PlyRole::X) != roles.end();
    // Room for the items the data can hold (each takes at least its scalars and list counts):
    // growing the vectors instead copies them over and over.
    std::uint64_t item_bytes = 0;
    for (const PlyProperty& prop : e.properties)
      item_bytes += ply_type_bytes(prop.is_list ? prop.count_type : prop.type);
    const auto items = static_cast<std::size_t>(
        std::min<std::uint64_t>(e.count, static_cast<std::uint64_t>(end - p) / std::max<std::uint64_t>(item_bytes, 1)));
    if (is_vertex) out.soup.points.reserve(out.soup.points.size() + items);
    if (std::find(roles.begin(), roles.end(), PlyRole::Corners) != roles.end()) {
      out.starts.reserve(out.starts.size() + items);
      out.corners.reserve(out.corners.size() + 3 * items);
    }
    for (std::uint64_t item = 0; item < e.count; ++item) {
      Vec3 v;
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& prop = e.properties[k];
        if (!prop.is_list) {
          const std::size_t bytes = ply_type_bytes(prop.type);
          if (static_cast<std::size_t>(end - p) < bytes) return std::nullopt;
          switch (roles[k]) {
            case PlyRole::X:
              v.x = B::real(prop.type, p);
              break;
            case PlyRole::Y:
              v.y = B::real(prop.type, p);
              break;
            case PlyRole::Z:
              v.z = B::real(prop.type, p);
              break;
            default:
              break;
          }
          p += bytes;
          continue;
        }
        const std::size_t count_bytes = ply_type_bytes(prop.count_type);
        if (static_cast<std::size_t>(end - p) < count_bytes) return std::nullopt;
        const std::int64_t count = B::integer(prop.count_type, p);
        p += count_bytes;
        const std::size_t bytes = ply_type_bytes(prop.type);
        if (count < 0 || static_cast<std::uint64_t>(count) > static_cast<std::size_t>(end - p) / bytes)
          return std::nullopt;
        if (roles[k] == PlyRole::Corners) {
          for (std::int64_t c = 0; c < count; ++c, p += bytes)
            out.corners.push_back(ply_corner(prop.type, B::integer(prop.type, p)));
          out.starts.push_back(out.corners.size());
        } else {
          p += static_cast<std::size_t>(count) * bytes;
        }
      }
      if (is_vertex) out.soup.points.push_back(v);
    }
  }
  out.soup.faces = FaceList(std::move(out.corners), std::move(out.starts));
  return std::move(out.soup);
}

// The ASCII data: white-space separated tokens across lines, each one whole and of its
// property's type (a real as parse_real reads it, an integer within the range of the type
// CGAL reads it with, no '+').
std::optional<PolygonSoup> parse_ascii_ply(const PlyHeader& header, std::string_view data) {
  const char* p = data.data();
  const char* const end = data.data() + data.size();
  PlySoupBuilder out;
  auto integer = [&](PlyType t, std::int64_t& value) {
    p = skip_spaces(p, end);
    const auto [min, max] = ply_ascii_range(t);
    return parse_integer(p, end, min, max, value);
  };
  auto real = [&](PlyType t, double& value) {
    p = skip_spaces(p, end);
    if (t == PlyType::Float64) return parse_real(p, end, value);
    float f = 0;
    if (!parse_real(p, end, f)) return false;
    value = f;
    return true;
  };
  for (const PlyElement& e : header.elements) {
    const std::vector<PlyRole> roles = ply_roles(e);
    const bool is_vertex = std::find(roles.begin(), roles.end(), PlyRole::X) != roles.end();
    for (std::uint64_t item = 0; item < e.count; ++item) {
      Vec3 v;
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& prop = e.properties[k];
        std::int64_t n = 0;
        double d = 0;
        if (!prop.is_list) {
          if (ply_type_is_integer(prop.type) ? !integer(prop.type, n) : !real(prop.type, d))
            return std::nullopt;
          if (roles[k] == PlyRole::X) v.x = d;
          if (roles[k] == PlyRole::Y) v.y = d;
          if (roles[k] == PlyRole::Z) v.z = d;
          continue;
        }
        std::int64_t count = 0;
        if (!integer(prop.count_type, count) || count < 0 ||
            static_cast<std::uint64_t>(count) > ply_type_max(prop.count_type))
          return std::nullopt;
        for (std::int64_t c = 0; c < count; ++c) {
          if (ply_type_is_integer(prop.type) ? !integer(prop.type, n) : !real(prop.type, d))
            return std::nullopt;
          if (roles[k] == PlyRole::Corners) out.corners.push_back(ply_corner(prop.type, n));
        }
        if (roles[k] == PlyRole::Corners) out.starts.push_back(out.corners.size());
      }
      if (is_vertex) out.soup.points.push_back(v);
    }
  }
  out.soup.faces = FaceList(std::move(out.corners), std::move(out.starts));
  return std::move(out.soup);
}

PolygonSoup read_ply(const FileBytes& file, const std::string& path, bool fast) {
  const std::uintmax_t file_size = file.size();
  MemoryStream is(file.view());
  const PlyHeader header = read_ply_header(is, path);
  check_ply_semantics(header, path);
  const std::uint64_t data_offset = static_cast<std::uint64_t>(is.tellg());
  // At the end of the file (no '\n' after end_header) tellg fails: left to the old path.
  if (fast && data_offset <= file_size) {
    const std::string_view data = file.view().substr(static_cast<std::size_t>(data_offset));
    std::optional<PolygonSoup> soup;
    if (header.format == PlyFormat::Ascii)
      soup = parse_ascii_ply(header, data);
    else if (header.format == PlyFormat::BinaryLittleEndian)
      soup = parse_binary_ply<false>(header, data);
    else
      soup = parse_binary_ply<true>(header, data);
    if (soup) return std::move(*soup);
  }
  if (header.format == PlyFormat::Ascii)
    walk_ascii_ply(is, header, path);
  else
    walk_binary_ply(is, header, file_size - data_offset, path);

  is.clear();
  is.seekg(0);
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  if (!CGAL::IO::read_PLY(is, points, polygons, CGAL::parameters::verbose(false)))
    fail_read(path, "not a valid PLY file (CGAL's reader failed on its data)");
  return to_soup(points, polygons);
}

// ---------------------------------------------------------------------------------------
// STL: decide the encoding here, then let CGAL read it.

// CGAL's STL reader keeps a std::map of the points it has seen (this is how it merges the
// corners of adjacent triangles), so the point type needs a strict weak order even when a
// binary file holds NaNs: numbers compare by value (so -0 == 0), NaNs equal each other and
// sort last.
struct StlPoint {
  std::array<double, 3> c{};
  double& operator[](std::size_t i) { return c[i]; }
  double operator[](std::size_t i) const { return c[i]; }
  friend bool operator<(const StlPoint& a, const StlPoint& b) {
    for (int i = 0; i < 3; ++i) {
      const bool na = std::isnan(a.c[i]);
      const bool nb = std::isnan(b.c[i]);
      if (na != nb) return nb;
      if (!na && a.c[i] != b.c[i]) return a.c[i] < b.c[i];
    }
    return false;
  }
};

// A binary STL is an 80-byte header, a 4-byte triangle count, then 50 bytes per triangle.
constexpr std::uintmax_t kStlHeaderBytes = 84;
constexpr std::uintmax_t kStlBytesPerTriangle = 50;

// Binary STL triangles from byte 84 (the caller checked that `count` of them fit), their
// corners merged as CGAL's reader merges them. The table lookups are the cost: the corners of
// a block of triangles are hashed first and their slots prefetched, then looked up in order.
PolygonSoup parse_binary_stl(std::string_view bytes, std::uint32_t count) {
  constexpr std::size_t kBlock = 16;  // triangles per prefetch round
  // A closed mesh has about half as many points as triangles.
  PointMerger<float> merger(count / 2);
  std::vector<Vec3> points;
  points.reserve(count / 2 + 3);
  std::vector<std::size_t> corners(3 * std::size_t{count});
  const char* data = bytes.data() + kStlHeaderBytes;
  std::array<std::array<float, 3>, 3 * kBlock> c{};
  std::array<std::array<std::uint32_t, 3>, 3 * kBlock> keys{};
  std::array<std::uint64_t, 3 * kBlock> hashes{};
  for (std::size_t first = 0; first < count; first += kBlock) {
    const std::size_t n = std::min<std::size_t>(kBlock, count - first);
    for (std::size_t t = 0; t < n; ++t) {
      // 12 bytes of normal, then three corners of three little-endian float32.
      const char* corner = data + (first + t) * kStlBytesPerTriangle + 12;
      for (std::size_t k = 0; k < 3; ++k) {
        std::array<float, 3>& v = c[3 * t + k];
        for (std::size_t i = 0; i < 3; ++i) {
          std::uint32_t raw = 0;
          std::memcpy(&raw, corner + 12 * k + 4 * i, 4);
          if constexpr (std::endian::native == std::endian::big) raw = __builtin_bswap32(raw);
          v[i] = std::bit_cast<float>(raw);
        }
        keys[3 * t + k] = PointMerger<float>::canonical(v);
        hashes[3 * t + k] = PointMerger<float>::hash(keys[3 * t + k]);
        merger.prefetch(hashes[3 * t + k]);
      }
    }
    for (std::size_t j = 0; j < 3 * n; ++j)
      corners[3 * first + j] = merger.index_of(c[j], keys[j], hashes[j], points);
  }
  return triangle_soup(std::move(points), std::move(corners));
}

// Follows CGAL's parse_ASCII_STL and read_ASCII_facet: white-space separated words; "facet"
// starts a facet that "endfacet" ends after exactly three "vertex" lines; every other word
// (normal, outer, loop, names, the normal's numbers) is skipped; a second "solid" before
// "endsolid" ends the parse; at least one "endsolid" and none missing. Coordinates are read
// as istream reads doubles (parse_real; anything else is left to CGAL).
std::optional<PolygonSoup> parse_ascii_stl(std::string_view bytes) {
  const char* p = bytes.data();
  const char* const end = bytes.data() + bytes.size();
  auto next_word = [&](std::string_view& word) {
    p = skip_spaces(p, end);
    if (p == end) return false;
    const char* e = token_end(p, end);
    word = std::string_view(p, static_cast<std::size_t>(e - p));
    p = e;
    return true;
  };
  PointMerger<double> merger(bytes.size() / 256);
  std::vector<Vec3> points;
  std::vector<std::size_t> corners;
  bool in_solid = false;
  bool solid_found = false;
  std::string_view word;
  while (next_word(word)) {
    if (word == "solid") {
      if (in_solid) break;
      in_solid = true;
    }
    if (word == "facet") {
      std::array<std::size_t, 3> ijk{};
      int count = 0;
      for (;;) {
        if (!next_word(word)) return std::nullopt;
        if (word == "endfacet") {
          if (count != 3) return std::nullopt;
          corners.insert(corners.end(), ijk.begin(), ijk.end());
          break;
        }
        if (word != "vertex") continue;
        if (count >= 3) return std::nullopt;
        std::array<double, 3> v{};
        if (!next_real(p, end, v[0]) || !next_real(p, end, v[1]) || !next_real(p, end, v[2]))
          return std::nullopt;
        const auto key = PointMerger<double>::canonical(v);
        ijk[static_cast<std::size_t>(count++)] =
            merger.index_of(v, key, PointMerger<double>::hash(key), points);
      }
    } else if (word == "endsolid") {
      in_solid = false;
      solid_found = true;
    }
  }
  if (in_solid || !solid_found) return std::nullopt;
  return triangle_soup(std::move(points), std::move(corners));
}

PolygonSoup read_stl(const FileBytes& file, const std::string& path, bool fast) {
  const std::uintmax_t file_size = file.size();
  const std::string_view bytes = file.view();

  // CGAL's rule: after leading white space, "solid" followed by ' ', '\n' or '\r' means ASCII.
  std::size_t first_word = 0;
  while (first_word < bytes.size() && is_space(bytes[first_word])) ++first_word;
  const bool solid = bytes.size() - first_word >= 6 && bytes.substr(first_word, 5) == "solid" &&
                     (bytes[first_word + 5] == ' ' || bytes[first_word + 5] == '\n' ||
                      bytes[first_word + 5] == '\r');

  std::uint32_t claimed = 0;
  bool count_looks_like_text = false;
  if (file_size >= kStlHeaderBytes) {
    std::array<unsigned char, 4> raw{};
    std::memcpy(raw.data(), bytes.data() + 80, 4);
    for (int k = 0; k < 4; ++k) claimed |= std::uint32_t{raw[k]} << (8 * k);
    count_looks_like_text = std::all_of(raw.begin(), raw.end(), [](unsigned char b) {
      return (b >= 0x20 && b < 0x7f) || (b >= 0x09 && b <= 0x0d);
    });
  }
  const bool binary_fits =
      file_size >= kStlHeaderBytes &&
      kStlHeaderBytes + kStlBytesPerTriangle * std::uintmax_t{claimed} <= file_size;

  std::vector<StlPoint> points;
  std::vector<std::array<std::size_t, 3>> triangles;
  const auto params = CGAL::parameters::verbose(false);
  if (solid && (!binary_fits || count_looks_like_text)) {
    // ASCII. Should CGAL's ASCII parse fail, its binary fallback can only succeed when the
    // binary layout fits the file size, that is for a genuine binary file whose header starts
    // with "solid" and whose triangle count happens to be printable: then its result is right.
    // Except that the fallback reports success on a file shorter than the 80-byte header (it
    // takes it for an empty binary file): trailing spaces, harmless to the ASCII parse, make
    // that impossible.
    if (fast)
      if (std::optional<PolygonSoup> soup = parse_ascii_stl(bytes)) return std::move(*soup);
    const char* problem =
        "not a valid ASCII STL file (a malformed facet, a facet without exactly three "
        "vertices, or no endsolid)";
    if (file_size < kStlHeaderBytes) {
      std::string padded(bytes);
      padded.append(kStlHeaderBytes, ' ');
      std::istringstream memory(std::move(padded));
      if (!CGAL::IO::read_STL(memory, points, triangles, params)) fail_read(path, problem);
    } else {
      MemoryStream is(bytes);
      if (!CGAL::IO::read_STL(is, points, triangles, params)) fail_read(path, problem);
    }
  } else if (solid) {
    // A binary file whose header starts with "solid", as some exporters write: CGAL would try
    // ASCII first, so its reader is given the bytes with the word hidden.
    if (fast) return parse_binary_stl(bytes, claimed);
    std::string copy(bytes);
    std::fill_n(copy.begin(), 80, 'x');
    std::istringstream memory(std::move(copy));
    if (!CGAL::IO::read_STL(memory, points, triangles, params))
      fail_read(path, "not a valid binary STL file");
  } else {
    if (file_size < kStlHeaderBytes)
      fail_read(path, "not a valid STL file: it does not start with 'solid' (ASCII) and is " +
                          std::to_string(file_size) + " bytes, less than the " +
                          std::to_string(kStlHeaderBytes) + "-byte header of a binary STL");
    if (!binary_fits)
      fail_read(path, "truncated or corrupt binary STL file: its header claims " +
                          std::to_string(claimed) + " triangles, which need " +
                          std::to_string(kStlHeaderBytes + kStlBytesPerTriangle * claimed) +
                          " bytes, but the file has " + std::to_string(file_size) + " bytes");
    // CGAL takes a file with fewer than six bytes after its leading white space for an empty
    // one; left to it.
    if (fast && bytes.size() - first_word >= 6) return parse_binary_stl(bytes, claimed);
    MemoryStream is(bytes);
    if (!CGAL::IO::read_STL(is, points, triangles, params))
      fail_read(path, "not a valid binary STL file");
  }
  return to_soup(points, triangles);
}

// ---------------------------------------------------------------------------------------
// Writing.

// Removes the temporary file unless the rename went through.
class TempFileGuard {
 public:
  explicit TempFileGuard(fs::path path) : path_(std::move(path)) {}
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;
  ~TempFileGuard() {
    if (!released_) {
      std::error_code ec;
      fs::remove(path_, ec);
    }
  }
  void release() { released_ = true; }

 private:
  fs::path path_;
  bool released_ = false;
};

// `.<name>.rdmesh-tmp-<pid>-<counter><ext>`: hidden, unique within and across processes,
// and with the target's extension so that a leftover (after a crash) is recognizable.
fs::path temporary_path_for(const fs::path& target) {
  static std::atomic<unsigned long> counter{0};
  const std::string name = "." + target.filename().string() + ".rdmesh-tmp-" +
                           std::to_string(::getpid()) + "-" + std::to_string(counter++) +
                           target.extension().string();
  return target.parent_path() / name;
}

void write_atomically(const std::string& path, const std::function<bool(std::ostream&)>& write) {
  const fs::path target(path);
  if (!target.has_filename()) fail_write(path, "the path names a directory, not a file");
  const fs::path directory = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  if (!fs::is_directory(directory, ec))
    fail_write(path, "the directory '" + directory.string() + "' does not exist");
  if (fs::is_directory(target, ec)) fail_write(path, "it is a directory");

  const fs::path temporary = temporary_path_for(target);
  TempFileGuard guard(temporary);
  {
    std::ofstream os(temporary, std::ios::binary | std::ios::trunc);
    if (!os)
      fail_write(path, "cannot create the temporary file '" + temporary.string() + "' (" +
                           std::strerror(errno) + ")");
    bool ok = false;
    try {
      ok = write(os);
    } catch (const std::exception& e) {
      fail_write(path, std::string("writing failed: ") + e.what());
    }
    os.flush();
    ok = ok && os.good();
    os.close();
    if (!ok || os.fail())
      fail_write(path, "writing the temporary file '" + temporary.string() +
                           "' failed (disk full, quota or file size limit?)");
  }
  fs::rename(temporary, target, ec);
  if (ec)
    fail_write(path, "renaming the temporary file '" + temporary.string() +
                         "' over it failed: " + ec.message());
  guard.release();
}

// 17 significant digits make every double survive the round trip through text.
constexpr int kTextDigits = 17;

}  // namespace

// A mesh with an index out of range would make the writers read out of bounds, and a NaN
// would reach CGAL's predicates (STL normals); neither can be written faithfully.
void check_mesh_writable(const std::string& path, const TriangleMesh& mesh) {
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (!is_finite(mesh.vertices[v]))
      fail_write(path, "vertex " + std::to_string(v) + " has a coordinate that is not finite");
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t])
      if (v >= mesh.vertices.size())
        fail_write(path, "triangle " + std::to_string(t) + " uses vertex " + std::to_string(v) +
                             ", but the mesh has " + std::to_string(mesh.vertices.size()) +
                             " vertices");
}

std::string lowercase_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool is_supported_mesh_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  return std::any_of(kSupportedExtensions.begin(), kSupportedExtensions.end(),
                     [&](const char* e) { return ext == e; });
}

FaceList::FaceList(std::initializer_list<std::initializer_list<std::size_t>> faces) {
  for (const auto& face : faces) push_back(face);
}

FaceList::FaceList(std::vector<std::size_t> corners, std::vector<std::size_t> starts)
    : corners_(std::move(corners)), starts_(std::move(starts)) {}

PolygonSoup read_polygon_soup(const std::string& path) {
  return detail::read_polygon_soup(path, detail::ReadOptions{});
}

PolygonSoup detail::read_polygon_soup(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found) fail_read(path, "the file does not exist");
  if (ec) fail_read(path, ec.message());
  if (status.type() == fs::file_type::directory) fail_read(path, "it is a directory, not a file");
  if (status.type() != fs::file_type::regular) fail_read(path, "it is not a regular file");
  if (!is_supported_mesh_extension(path)) fail_read(path, unsupported_extension_problem(path));
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) fail_read(path, ec.message());
  if (size == 0) fail_read(path, "the file is empty");

  const std::string ext = lower_extension(path);
  try {
    const FileBytes file(path, options.memory_map);
    if (file.size() == 0) fail_read(path, "the file is empty");
    if (ext == ".off") return read_off(file, path, options.fast);
    if (ext == ".obj") return read_obj(file, path, options.fast);
    if (ext == ".ply") return read_ply(file, path, options.fast);
    return read_stl(file, path, options.fast);
  } catch (const IoError&) {
    throw;
  } catch (const std::bad_alloc&) {
    fail_read(path, "out of memory while reading it");
  } catch (const std::exception& e) {
    fail_read(path, std::string("the reader failed: ") + e.what());
  }
}

void write_mesh(const std::string& path, const TriangleMesh& mesh) {
  if (!is_supported_mesh_extension(path)) fail_write(path, unsupported_extension_problem(path));
  check_mesh_writable(path, mesh);
  std::vector<Point> points;
  points.reserve(mesh.vertices.size());
  for (const Vec3& p : mesh.vertices) points.emplace_back(p.x, p.y, p.z);
  const auto& triangles = mesh.triangles;
  const std::string ext = lower_extension(path);
  const auto params = CGAL::parameters::stream_precision(kTextDigits);

  write_atomically(path, [&](std::ostream& os) {
    if (ext == ".off") return CGAL::IO::write_OFF(os, points, triangles, params);
    if (ext == ".obj") return CGAL::IO::write_OBJ(os, points, triangles, params);
    if (ext == ".ply") {
      // Binary PLY stores the doubles themselves. CGAL writes native byte order under a
      // little-endian header, so a big-endian host falls back to ASCII.
      if constexpr (std::endian::native == std::endian::little)
        CGAL::IO::set_mode(os, CGAL::IO::BINARY);
      else
        CGAL::IO::set_mode(os, CGAL::IO::ASCII);
      return CGAL::IO::write_PLY(os, points, triangles, params);
    }
    // ASCII STL: binary STL stores float32, which would move the vertices off the surface.
    CGAL::IO::set_mode(os, CGAL::IO::ASCII);
    return CGAL::IO::write_STL(os, points, triangles, params);
  });
}

void write_text_file_atomically(const std::string& path, const std::string& text) {
  write_atomically(path, [&](std::ostream& os) {
    os.write(text.data(), static_cast<std::streamsize>(text.size()));
    return static_cast<bool>(os);
  });
}

}  // namespace rdmesh
