// Mesh file formats: OBJ, OFF and PLY readers (structural checks only) and ASCII writers.
#include "mesh/polygon_mesh.h"

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/format.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <optional>
#include <ostream>
#include <string_view>

namespace dupin {

namespace {

// ---------------------------------------------------------------------------------------------
// Text helpers

std::string readAll(std::istream& in, const std::string& name) {
  std::string data;
  char buffer[1 << 16];
  for (;;) {
    in.read(buffer, sizeof buffer);
    data.append(buffer, static_cast<size_t>(in.gcount()));
    if (!in) break;
  }
  if (in.bad()) throw InputError(name, "read error");
  return data;
}

/// A token for an error message: quoted, at most 40 characters, non-printable bytes escaped.
std::string quoteToken(std::string_view s) {
  std::string out = "\"";
  for (size_t i = 0; i < s.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 32 && c < 127) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  if (s.size() > 40) out += "...";
  return out + "\"";
}

bool parseDouble(std::string_view token, double& x) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;
  if (first == last || *first == '+' || (*first == '-' && token.front() == '+')) return false;
  const auto [end, ec] = std::from_chars(first, last, x);
  if (end != last) return false;
  if (ec == std::errc::result_out_of_range) {
    // Overflow becomes infinity (refused later as such); subnormals are kept.
    const std::string copy(first, last);
    x = std::strtod(copy.c_str(), nullptr);
    return true;
  }
  return ec == std::errc();
}

bool parseInteger(std::string_view token, long long& x) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;
  if (first == last || *first == '+' || (*first == '-' && token.front() == '+')) return false;
  const auto [end, ec] = std::from_chars(first, last, x);
  return ec == std::errc() && end == last;
}

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

/// Reads text line by line or token by token, counting lines for error messages.
class TextScanner {
public:
  TextScanner(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  /// The next line split into tokens, without a `#` comment if `stripComments`. False at the end.
  bool nextLine(std::vector<std::string_view>& tokens, bool stripComments) {
    tokens.clear();
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    std::string_view line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    line_ = ++linesBefore_;
    if (stripComments) line = line.substr(0, line.find('#'));
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && isSpace(line[i])) ++i;
      const size_t start = i;
      while (i < line.size() && !isSpace(line[i])) ++i;
      if (i > start) tokens.push_back(line.substr(start, i - start));
    }
    return true;
  }

  /// The next line that has tokens (after removing comments), or false at the end.
  bool nextNonEmptyLine(std::vector<std::string_view>& tokens) {
    while (nextLine(tokens, true)) {
      if (!tokens.empty()) return true;
    }
    return false;
  }

  /// The next whitespace-separated token, across lines. False at the end.
  bool nextToken(std::string_view& token) {
    while (pos_ < text_.size() && (isSpace(text_[pos_]) || text_[pos_] == '\n')) {
      if (text_[pos_] == '\n') ++linesBefore_;
      ++pos_;
    }
    if (pos_ >= text_.size()) return false;
    const size_t start = pos_;
    while (pos_ < text_.size() && !isSpace(text_[pos_]) && text_[pos_] != '\n') ++pos_;
    token = text_.substr(start, pos_ - start);
    line_ = linesBefore_ + 1;
    return true;
  }

  size_t position() const { return std::min(pos_, text_.size()); }
  size_t remainingBytes() const { return text_.size() - position(); }
  /// Line of the last line or token returned (1-based).
  int line() const { return line_; }
  /// Number of the last line of the text.
  int lastLine() const { return linesBefore_ + (pos_ < text_.size() ? 1 : 0); }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(name_, "line " + std::to_string(line_) + ": " + what);
  }
  double number(std::string_view token) const {
    double x;
    if (!parseDouble(token, x)) fail("malformed number " + quoteToken(token));
    return x;
  }
  long long integer(std::string_view token) const {
    long long x;
    if (!parseInteger(token, x)) fail("malformed integer " + quoteToken(token));
    return x;
  }

private:
  std::string_view text_;
  const std::string& name_;
  size_t pos_ = 0;
  int linesBefore_ = 0;
  int line_ = 0;
};

/// Empty if p is finite, else "vertex i has a NaN coordinate" or "... an infinite coordinate".
std::string nonFiniteVertex(const Eigen::Vector3d& p, size_t index) {
  if (p.allFinite()) return {};
  const bool nan = p.array().isNaN().any();
  return "vertex " + std::to_string(index) + (nan ? " has a NaN coordinate" : " has an infinite coordinate");
}

std::string outOfRange(size_t face, long long index, size_t numVertices) {
  return "face " + std::to_string(face) + ": vertex index " + std::to_string(index) +
         " is out of range (the file has " + std::to_string(numVertices) + " vertices)";
}

std::string tooFewVertices(size_t face, long long count) {
  return "face " + std::to_string(face) + " has " + std::to_string(count) + " vertices, at least 3 are required";
}

std::string extensionOf(const std::string& path) {
  return lowerCase(std::filesystem::path(path).extension().string());
}

// ---------------------------------------------------------------------------------------------
// OBJ

/// The vertex index of an OBJ face token "v", "v/vt", "v/vt/vn" or "v//vn" (1-based or negative).
long long objVertexIndex(const TextScanner& scanner, std::string_view token) {
  const size_t slash = token.find('/');
  long long index;
  if (!parseInteger(token.substr(0, slash), index)) scanner.fail("malformed face vertex " + quoteToken(token));
  if (slash != std::string_view::npos) {
    // Texture and normal indices are not used, but must be well formed.
    std::string_view rest = token.substr(slash + 1);
    const size_t second = rest.find('/');
    const std::string_view vt = rest.substr(0, second);
    const std::string_view vn = second == std::string_view::npos ? std::string_view() : rest.substr(second + 1);
    long long unused;
    if ((!vt.empty() && !parseInteger(vt, unused)) || (second != std::string_view::npos && !parseInteger(vn, unused))) {
      scanner.fail("malformed face vertex " + quoteToken(token));
    }
  }
  return index;
}

// ---------------------------------------------------------------------------------------------
// PLY

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<PlyType> plyType(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::Int8;
  if (s == "uchar" || s == "uint8") return PlyType::UInt8;
  if (s == "short" || s == "int16") return PlyType::Int16;
  if (s == "ushort" || s == "uint16") return PlyType::UInt16;
  if (s == "int" || s == "int32") return PlyType::Int32;
  if (s == "uint" || s == "uint32") return PlyType::UInt32;
  if (s == "float" || s == "float32") return PlyType::Float32;
  if (s == "double" || s == "float64") return PlyType::Float64;
  return std::nullopt;
}

size_t plyTypeSize(PlyType t) {
  switch (t) {
  case PlyType::Int8:
  case PlyType::UInt8:
    return 1;
  case PlyType::Int16:
  case PlyType::UInt16:
    return 2;
  case PlyType::Int32:
  case PlyType::UInt32:
  case PlyType::Float32:
    return 4;
  case PlyType::Float64:
    return 8;
  }
  return 8;
}

bool isIntegerType(PlyType t) {
  return t != PlyType::Float32 && t != PlyType::Float64;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32; ///< scalar type, or item type of a list
  bool isList = false;
  PlyType countType = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
};

/// Where the element loop is, for messages about truncated data.
struct PlyPosition {
  const PlyElement* element = nullptr;
  long long index = 0;
  std::string describe() const {
    return element->name + " " + std::to_string(index) + " of " + std::to_string(element->count);
  }
};

/// Values of an ASCII PLY body: whitespace-separated tokens.
class PlyAsciiSource {
public:
  PlyAsciiSource(TextScanner& scanner, const PlyPosition& position) : scanner_(scanner), position_(position) {}
  double scalar(PlyType) { return scanner_.number(token()); }
  long long integer(PlyType) { return scanner_.integer(token()); }
  void skip(PlyType) { token(); }
  /// Refuses a list length that the rest of the file cannot hold (two bytes per value at least).
  void requireItems(long long count, PlyType) {
    if (count > 0 && static_cast<unsigned long long>(count) > scanner_.remainingBytes() / 2 + 1) truncated();
  }
  [[noreturn]] void fail(const std::string& what) const { scanner_.fail(what); }

private:
  std::string_view token() {
    std::string_view t;
    if (!scanner_.nextToken(t)) truncated();
    return t;
  }
  [[noreturn]] void truncated() const { scanner_.fail("truncated data: the file ends in " + position_.describe()); }
  TextScanner& scanner_;
  const PlyPosition& position_;
};

/// Values of a binary PLY body in either byte order.
class PlyBinarySource {
public:
  PlyBinarySource(std::string_view data, size_t offset, bool bigEndian, const std::string& name,
                  const PlyPosition& position)
      : data_(data), pos_(offset), name_(name), position_(position) {
    const std::uint16_t one = 1;
    unsigned char firstByte;
    std::memcpy(&firstByte, &one, 1);
    swap_ = (firstByte == 1) == bigEndian;
  }
  double scalar(PlyType t) {
    switch (t) {
    case PlyType::Float32:
      return load<float>();
    case PlyType::Float64:
      return load<double>();
    default:
      return static_cast<double>(integer(t));
    }
  }
  long long integer(PlyType t) {
    switch (t) {
    case PlyType::Int8:
      return load<std::int8_t>();
    case PlyType::UInt8:
      return load<std::uint8_t>();
    case PlyType::Int16:
      return load<std::int16_t>();
    case PlyType::UInt16:
      return load<std::uint16_t>();
    case PlyType::Int32:
      return load<std::int32_t>();
    case PlyType::UInt32:
      return load<std::uint32_t>();
    default:
      fail("integer expected"); // excluded by the header checks
    }
  }
  void skip(PlyType t) { advance(plyTypeSize(t)); }
  void requireItems(long long count, PlyType t) {
    if (count > 0 && static_cast<unsigned long long>(count) > (data_.size() - pos_) / plyTypeSize(t)) truncated();
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(name_, what + " (binary data, byte " + std::to_string(pos_) + ")");
  }

private:
  template <class T>
  T load() {
    const char* p = advance(sizeof(T));
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, p, sizeof(T));
    if (swap_) std::reverse(bytes, bytes + sizeof(T));
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    return value;
  }
  const char* advance(size_t n) {
    if (n > data_.size() - pos_) truncated();
    const char* p = data_.data() + pos_;
    pos_ += n;
    return p;
  }
  [[noreturn]] void truncated() const { fail("truncated data: the file ends in " + position_.describe()); }

  std::string_view data_;
  size_t pos_;
  const std::string& name_;
  const PlyPosition& position_;
  bool swap_ = false;
};

PlyHeader readPlyHeader(TextScanner& scanner, const std::string& name) {
  std::vector<std::string_view> tokens;
  if (!scanner.nextLine(tokens, false) || tokens.size() != 1 || tokens[0] != "ply") {
    throw InputError(name, "not a PLY file (the first line must be \"ply\")");
  }
  PlyHeader header;
  bool haveFormat = false;
  for (;;) {
    if (!scanner.nextLine(tokens, false)) throw InputError(name, "truncated PLY header: no end_header line");
    if (tokens.empty() || tokens[0] == "comment" || tokens[0] == "obj_info") continue;
    const std::string_view keyword = tokens[0];
    if (keyword == "end_header") break;
    if (keyword == "format") {
      if (tokens.size() < 2) scanner.fail("format line without a format");
      if (tokens[1] == "ascii") {
        header.format = PlyFormat::Ascii;
      } else if (tokens[1] == "binary_little_endian") {
        header.format = PlyFormat::BinaryLittleEndian;
      } else if (tokens[1] == "binary_big_endian") {
        header.format = PlyFormat::BinaryBigEndian;
      } else {
        scanner.fail("unknown PLY format " + quoteToken(tokens[1]));
      }
      haveFormat = true;
    } else if (keyword == "element") {
      if (tokens.size() != 3) scanner.fail("element line must be \"element NAME COUNT\"");
      PlyElement element;
      element.name = std::string(tokens[1]);
      element.count = scanner.integer(tokens[2]);
      if (element.count < 0) scanner.fail("negative element count " + quoteToken(tokens[2]));
      if (element.count > INT_MAX) {
        scanner.fail("absurd header count: " + std::to_string(element.count) + " " + element.name + " elements");
      }
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) scanner.fail("property line before any element line");
      PlyProperty property;
      if (tokens.size() >= 2 && tokens[1] == "list") {
        if (tokens.size() != 5) scanner.fail("list property line must be \"property list COUNTTYPE ITEMTYPE NAME\"");
        const auto countType = plyType(tokens[2]);
        const auto itemType = plyType(tokens[3]);
        if (!countType) scanner.fail("unknown property type " + quoteToken(tokens[2]));
        if (!itemType) scanner.fail("unknown property type " + quoteToken(tokens[3]));
        if (!isIntegerType(*countType)) scanner.fail("list count type must be an integer type");
        property.isList = true;
        property.countType = *countType;
        property.type = *itemType;
        property.name = std::string(tokens[4]);
      } else {
        if (tokens.size() != 3) scanner.fail("property line must be \"property TYPE NAME\"");
        const auto type = plyType(tokens[1]);
        if (!type) scanner.fail("unknown property type " + quoteToken(tokens[1]));
        property.type = *type;
        property.name = std::string(tokens[2]);
      }
      header.elements.back().properties.push_back(std::move(property));
    } else {
      scanner.fail("unknown PLY header keyword " + quoteToken(keyword));
    }
  }
  if (!haveFormat) throw InputError(name, "PLY header has no format line");
  return header;
}

/// Reads the elements of a PLY body from `source` (ASCII tokens or binary values).
template <class Source>
void readPlyBody(Source& source, const PlyHeader& header, const std::array<int, 3>& xyz, int faceList,
                 long long numVertices, PlyPosition& position, PolygonMesh& mesh) {
  for (const PlyElement& element : header.elements) {
    if (element.properties.empty()) continue; // no data at all
    const bool isVertex = element.name == "vertex";
    const bool isFace = element.name == "face";
    position.element = &element;
    // The counts were checked against the file size, so these reservations are bounded by it.
    if (isVertex) mesh.vertices.reserve(element.count);
    if (isFace) mesh.faces.reserve(element.count);
    for (long long i = 0; i < element.count; ++i) {
      position.index = i;
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      std::vector<int> face;
      for (int j = 0; j < static_cast<int>(element.properties.size()); ++j) {
        const PlyProperty& property = element.properties[j];
        if (property.isList) {
          const long long count = source.integer(property.countType);
          if (count < 0) source.fail(element.name + " " + std::to_string(i) + ": negative list length");
          source.requireItems(count, property.type);
          if (isFace && j == faceList) {
            if (count < 3) source.fail(tooFewVertices(i, count));
            face.resize(count);
            for (long long k = 0; k < count; ++k) {
              const long long index = source.integer(property.type);
              if (index < 0 || index >= numVertices) source.fail(outOfRange(i, index, numVertices));
              face[k] = static_cast<int>(index);
            }
          } else {
            for (long long k = 0; k < count; ++k) source.skip(property.type);
          }
        } else if (isVertex && (j == xyz[0] || j == xyz[1] || j == xyz[2])) {
          p[j == xyz[0] ? 0 : j == xyz[1] ? 1 : 2] = source.scalar(property.type);
        } else {
          source.skip(property.type);
        }
      }
      if (isVertex) {
        if (const std::string bad = nonFiniteVertex(p, i); !bad.empty()) source.fail(bad);
        mesh.vertices.push_back(p);
      } else if (isFace) {
        mesh.faces.push_back(std::move(face));
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Writers

/// Buffered text output with exact numbers.
class TextWriter {
public:
  explicit TextWriter(std::ostream& out) : out_(out) { buffer_.reserve(kFlushSize + 256); }
  ~TextWriter() { flush(); }
  TextWriter& operator<<(std::string_view s) {
    buffer_ += s;
    if (buffer_.size() > kFlushSize) flush();
    return *this;
  }
  TextWriter& operator<<(double x) {
    char text[40];
    // Same as printf("%.17g"), independent of the locale: enough digits for an exact round trip.
    const auto result = std::to_chars(text, text + sizeof text, x, std::chars_format::general, 17);
    return *this << std::string_view(text, result.ptr - text);
  }
  TextWriter& operator<<(long long i) {
    char text[24];
    const auto result = std::to_chars(text, text + sizeof text, i);
    return *this << std::string_view(text, result.ptr - text);
  }
  TextWriter& operator<<(int i) { return *this << static_cast<long long>(i); }
  TextWriter& operator<<(size_t i) { return *this << static_cast<long long>(i); }
  void flush() {
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }

private:
  static constexpr size_t kFlushSize = 1 << 20;
  std::ostream& out_;
  std::string buffer_;
};

void writeVertexLines(TextWriter& w, const PolygonMesh& mesh, std::string_view prefix) {
  for (const Eigen::Vector3d& p : mesh.vertices) w << prefix << p.x() << " " << p.y() << " " << p.z() << "\n";
}

/// One face per line: `prefix` (and the vertex count if `withCount`), then indices plus `offset`.
void writeFaceLines(TextWriter& w, const PolygonMesh& mesh, std::string_view prefix, bool withCount, int offset) {
  for (const std::vector<int>& face : mesh.faces) {
    w << prefix;
    if (withCount) w << face.size();
    for (size_t i = 0; i < face.size(); ++i) {
      if (withCount || i > 0) w << " ";
      w << face[i] + offset;
    }
    w << "\n";
  }
}

} // namespace

// -----------------------------------------------------------------------------------------------

PolygonMesh readObj(std::istream& in, const std::string& name) {
  const std::string data = readAll(in, name);
  if (data.empty()) throw InputError(name, "file is empty");
  TextScanner scanner(data, name);
  PolygonMesh mesh;
  std::vector<int> faceLine; // for messages about indices checked at the end
  std::vector<std::string_view> tokens;
  while (scanner.nextLine(tokens, true)) {
    if (tokens.empty()) continue;
    if (tokens[0] == "v") {
      if (tokens.size() < 4) {
        scanner.fail("vertex " + std::to_string(mesh.vertices.size()) + " needs 3 coordinates, found " +
                     std::to_string(tokens.size() - 1));
      }
      const Eigen::Vector3d p(scanner.number(tokens[1]), scanner.number(tokens[2]), scanner.number(tokens[3]));
      if (const std::string bad = nonFiniteVertex(p, mesh.vertices.size()); !bad.empty()) scanner.fail(bad);
      if (mesh.vertices.size() >= static_cast<size_t>(INT_MAX)) scanner.fail("too many vertices");
      mesh.vertices.push_back(p);
    } else if (tokens[0] == "f") {
      const size_t f = mesh.faces.size();
      if (tokens.size() < 4) scanner.fail(tooFewVertices(f, static_cast<long long>(tokens.size()) - 1));
      std::vector<int> face(tokens.size() - 1);
      const long long nv = static_cast<long long>(mesh.vertices.size());
      for (size_t i = 1; i < tokens.size(); ++i) {
        long long index = objVertexIndex(scanner, tokens[i]);
        if (index == 0) scanner.fail("face " + std::to_string(f) + ": vertex index 0 is invalid (OBJ counts from 1)");
        if (index < 0) {
          // Relative to the vertices read so far: -1 is the last one.
          if (index < -nv) {
            scanner.fail("face " + std::to_string(f) + ": relative vertex index " + std::to_string(index) +
                         " is out of range (" + std::to_string(nv) + " vertices so far)");
          }
          index += nv;
        } else {
          index -= 1;
          if (index >= INT_MAX) scanner.fail(outOfRange(f, index + 1, mesh.vertices.size()));
        }
        face[i - 1] = static_cast<int>(index);
      }
      mesh.faces.push_back(std::move(face));
      faceLine.push_back(scanner.line());
    }
    // Other statements (vt, vn, g, o, s, usemtl, mtllib, l, p, ...) carry nothing dupin needs.
  }
  if (mesh.vertices.empty()) throw InputError(name, "no vertices (no \"v\" lines)");
  // Positive indices may refer to vertices defined further down, so they are checked at the end.
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int v : mesh.faces[f]) {
      if (v >= mesh.numVertices()) {
        throw InputError(name, "line " + std::to_string(faceLine[f]) + ": " +
                                   outOfRange(f, static_cast<long long>(v) + 1, mesh.vertices.size()));
      }
    }
  }
  return mesh;
}

PolygonMesh readOff(std::istream& in, const std::string& name) {
  const std::string data = readAll(in, name);
  if (data.empty()) throw InputError(name, "file is empty");
  TextScanner scanner(data, name);
  std::vector<std::string_view> tokens;
  if (!scanner.nextNonEmptyLine(tokens)) throw InputError(name, "no vertices (the file has only comments)");

  // Header keyword: [ST][C][N]OFF; 4OFF/nOFF (other dimensions) and binary OFF are refused.
  const std::string_view keyword = tokens[0];
  if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF") {
    scanner.fail("not an OFF file (the header must start with \"OFF\"), found " + quoteToken(keyword));
  }
  std::string_view prefix = keyword.substr(0, keyword.size() - 3);
  if (prefix.substr(0, 2) == "ST") prefix.remove_prefix(2);
  if (!prefix.empty() && prefix[0] == 'C') prefix.remove_prefix(1);
  if (!prefix.empty() && prefix[0] == 'N') prefix.remove_prefix(1);
  if (!prefix.empty()) scanner.fail("unsupported OFF variant " + quoteToken(keyword) + " (only 3D OFF is read)");
  std::vector<std::string_view> counts(tokens.begin() + 1, tokens.end());
  if (!counts.empty() && counts[0] == "BINARY") scanner.fail("binary OFF is not supported");
  if (counts.empty()) {
    if (!scanner.nextNonEmptyLine(tokens)) throw InputError(name, "truncated file: no vertex and face counts");
    counts = tokens;
  }
  if (counts.size() < 2) scanner.fail("expected \"VERTICES FACES EDGES\" counts");
  const long long nv = scanner.integer(counts[0]);
  const long long nf = scanner.integer(counts[1]);
  if (nv < 0 || nf < 0) scanner.fail("negative vertex or face count");
  if (nv == 0) scanner.fail("no vertices (the header declares 0)");
  // A vertex line takes at least 6 bytes ("0 0 0\n"), a face line at least 8 ("3 0 1 2\n").
  const double minimumBytes = 6.0 * static_cast<double>(nv) + 8.0 * static_cast<double>(nf) - 1.0;
  if (nv > INT_MAX || nf > INT_MAX || minimumBytes > static_cast<double>(scanner.remainingBytes())) {
    scanner.fail("absurd header counts: " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                 " faces cannot fit in the remaining " + std::to_string(scanner.remainingBytes()) +
                 " bytes (wrong header or truncated file)");
  }

  PolygonMesh mesh;
  mesh.vertices.reserve(nv);
  mesh.faces.reserve(nf);
  for (long long i = 0; i < nv; ++i) {
    if (!scanner.nextNonEmptyLine(tokens)) {
      throw InputError(name, "truncated file: expected " + std::to_string(nv) + " vertices, found " +
                                 std::to_string(i) + " (the file ends at line " + std::to_string(scanner.lastLine()) +
                                 ")");
    }
    if (tokens.size() < 3) {
      scanner.fail("vertex " + std::to_string(i) + " needs 3 coordinates, found " + std::to_string(tokens.size()));
    }
    const Eigen::Vector3d p(scanner.number(tokens[0]), scanner.number(tokens[1]), scanner.number(tokens[2]));
    if (const std::string bad = nonFiniteVertex(p, i); !bad.empty()) scanner.fail(bad);
    mesh.vertices.push_back(p);
  }
  for (long long f = 0; f < nf; ++f) {
    if (!scanner.nextNonEmptyLine(tokens)) {
      throw InputError(name, "truncated file: expected " + std::to_string(nf) + " faces, found " + std::to_string(f) +
                                 " (the file ends at line " + std::to_string(scanner.lastLine()) + ")");
    }
    const long long k = scanner.integer(tokens[0]);
    if (k < 3) scanner.fail(tooFewVertices(f, k));
    if (static_cast<long long>(tokens.size()) - 1 < k) {
      scanner.fail("face " + std::to_string(f) + " declares " + std::to_string(k) + " vertices but lists " +
                   std::to_string(tokens.size() - 1) + " (truncated line)");
    }
    std::vector<int> face(k);
    for (long long i = 0; i < k; ++i) {
      const long long index = scanner.integer(tokens[i + 1]);
      if (index < 0 || index >= nv) scanner.fail(outOfRange(f, index, nv));
      face[i] = static_cast<int>(index);
    }
    // Anything after the indices is a face colour.
    mesh.faces.push_back(std::move(face));
  }
  return mesh;
}

PolygonMesh readPly(std::istream& in, const std::string& name) {
  const std::string data = readAll(in, name);
  if (data.empty()) throw InputError(name, "file is empty");
  TextScanner scanner(data, name);
  const PlyHeader header = readPlyHeader(scanner, name);

  // Locate the vertex coordinates and the face index list.
  long long numVertices = 0;
  std::array<int, 3> xyz = {-1, -1, -1};
  int faceList = -1;
  bool haveVertex = false, haveFace = false;
  for (const PlyElement& element : header.elements) {
    if (element.name == "vertex") {
      if (haveVertex) throw InputError(name, "PLY header declares two vertex elements");
      haveVertex = true;
      numVertices = element.count;
      for (int j = 0; j < static_cast<int>(element.properties.size()); ++j) {
        const PlyProperty& property = element.properties[j];
        const int axis = property.name == "x" ? 0 : property.name == "y" ? 1 : property.name == "z" ? 2 : -1;
        if (axis < 0) continue;
        if (property.isList) throw InputError(name, "vertex property " + property.name + " must not be a list");
        xyz[axis] = j;
      }
      if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) throw InputError(name, "vertex element lacks x, y or z property");
    } else if (element.name == "face") {
      if (haveFace) throw InputError(name, "PLY header declares two face elements");
      haveFace = true;
      for (int j = 0; j < static_cast<int>(element.properties.size()); ++j) {
        const PlyProperty& property = element.properties[j];
        if (property.name != "vertex_indices" && property.name != "vertex_index") continue;
        if (!property.isList || !isIntegerType(property.type)) {
          throw InputError(name, "face property " + property.name + " must be a list of integers");
        }
        faceList = j;
        break;
      }
      if (faceList < 0 && element.count > 0) {
        throw InputError(name, "face element has no vertex_indices list property");
      }
    }
  }
  if (numVertices == 0) throw InputError(name, "no vertices (the header declares no vertex element or 0 vertices)");

  // Guard against absurd counts before reserving: the smallest possible size of every element.
  const bool ascii = header.format == PlyFormat::Ascii;
  double minimumBytes = 0.0;
  for (const PlyElement& element : header.elements) {
    double bytes = 0.0;
    for (int j = 0; j < static_cast<int>(element.properties.size()); ++j) {
      const PlyProperty& property = element.properties[j];
      const double items = property.isList && element.name == "face" && j == faceList ? 3.0 : 0.0;
      if (ascii) {
        bytes += 2.0 * (1.0 + items); // a digit and a separator per value
      } else {
        bytes += property.isList ? plyTypeSize(property.countType) + items * plyTypeSize(property.type)
                                 : plyTypeSize(property.type);
      }
    }
    minimumBytes += bytes * static_cast<double>(element.count);
  }
  if (ascii) minimumBytes -= 1.0; // the last value needs no separator
  if (minimumBytes > static_cast<double>(scanner.remainingBytes())) {
    std::string counts;
    for (const PlyElement& element : header.elements) {
      counts += (counts.empty() ? "" : ", ") + element.name + " " + std::to_string(element.count);
    }
    throw InputError(name, "absurd header counts: the elements (" + counts + ") cannot fit in the remaining " +
                               std::to_string(scanner.remainingBytes()) + " bytes (wrong header or truncated file)");
  }

  PolygonMesh mesh;
  PlyPosition position;
  if (ascii) {
    PlyAsciiSource source(scanner, position);
    readPlyBody(source, header, xyz, faceList, numVertices, position, mesh);
  } else {
    PlyBinarySource source(data, scanner.position(), header.format == PlyFormat::BinaryBigEndian, name, position);
    readPlyBody(source, header, xyz, faceList, numVertices, position, mesh);
  }
  return mesh;
}

PolygonMesh readMesh(const std::string& path) {
  const std::string extension = extensionOf(path);
  PolygonMesh (*reader)(std::istream&, const std::string&) = nullptr;
  if (extension == ".obj") {
    reader = readObj;
  } else if (extension == ".off") {
    reader = readOff;
  } else if (extension == ".ply") {
    reader = readPly;
  } else {
    throw InputError(path, extension.empty() ? "unknown mesh file extension: none (expected .obj, .off or .ply)"
                                             : "unknown mesh file extension " + quoteToken(extension) +
                                                   " (expected .obj, .off or .ply)");
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "cannot open file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot open file: ") + std::strerror(errno));
  return reader(in, path);
}

void writeObj(std::ostream& out, const PolygonMesh& mesh) {
  TextWriter w(out);
  w << "# dupin mesh: " << mesh.vertices.size() << " vertices, " << mesh.faces.size() << " faces\n";
  writeVertexLines(w, mesh, "v ");
  writeFaceLines(w, mesh, "f ", false, 1);
}

void writeOff(std::ostream& out, const PolygonMesh& mesh) {
  TextWriter w(out);
  w << "OFF\n" << mesh.vertices.size() << " " << mesh.faces.size() << " 0\n";
  writeVertexLines(w, mesh, "");
  writeFaceLines(w, mesh, "", true, 0);
}

void writePly(std::ostream& out, const PolygonMesh& mesh) {
  size_t largestFace = 0;
  for (const std::vector<int>& face : mesh.faces) largestFace = std::max(largestFace, face.size());
  TextWriter w(out);
  w << "ply\nformat ascii 1.0\ncomment written by dupin\nelement vertex " << mesh.vertices.size()
    << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << mesh.faces.size()
    << "\nproperty list " << (largestFace > 255 ? "int" : "uchar") << " int vertex_indices\nend_header\n";
  writeVertexLines(w, mesh, "");
  writeFaceLines(w, mesh, "", true, 0);
}

void writeMesh(const std::string& path, const PolygonMesh& mesh) {
  const std::string extension = extensionOf(path);
  void (*writer)(std::ostream&, const PolygonMesh&) = nullptr;
  if (extension == ".obj") {
    writer = writeObj;
  } else if (extension == ".off") {
    writer = writeOff;
  } else if (extension == ".ply") {
    writer = writePly;
  } else {
    throw OutputError(path, "unknown mesh file extension " + quoteToken(extension) + " (expected .obj, .off or .ply)");
  }
  writeFileAtomically(path, [&](std::ostream& out) { writer(out, mesh); });
}

} // namespace dupin
