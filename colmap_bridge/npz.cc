#include "colmap_bridge/npz.h"

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <limits>

#include "core/atomic_file.h"
#include "core/error.h"

namespace ento3d {
namespace {

constexpr uint32_t kEndOfCentralDirectory = 0x06054b50;
constexpr uint32_t kZip64EndLocator = 0x07064b50;
constexpr uint32_t kZip64End = 0x06064b50;
constexpr uint32_t kCentralHeader = 0x02014b50;
constexpr uint32_t kLocalHeader = 0x04034b50;
constexpr uint16_t kStored = 0;
constexpr uint16_t kDeflated = 8;

class Bytes {
 public:
  Bytes(const std::string& data, std::string source)
      : data_(data), source_(std::move(source)) {}
  template <typename T>
  T At(size_t offset, const char* what) const {
    Require<FormatError>(
        offset <= data_.size() && data_.size() - offset >= sizeof(T), source_,
        ": truncated zip: ", what, " at offset ", offset,
        " lies beyond the end (", data_.size(), " bytes)");
    T value;
    std::memcpy(&value, data_.data() + offset, sizeof(T));
    return value;
  }
  std::string Slice(size_t offset, size_t size, const char* what) const {
    Require<FormatError>(
        offset <= data_.size() && data_.size() - offset >= size, source_,
        ": truncated zip: ", what, " (", size, " bytes at offset ", offset,
        ") lies beyond the end");
    return data_.substr(offset, size);
  }
  size_t size() const { return data_.size(); }
  const std::string& source() const { return source_; }

 private:
  const std::string& data_;
  std::string source_;
};

std::string Inflate(const std::string& compressed, size_t size,
                    const std::string& source) {
  std::string out(size, '\0');
  z_stream stream{};
  // Negative window bits: a raw deflate stream, as zip stores it.
  Require<FormatError>(inflateInit2(&stream, -MAX_WBITS) == Z_OK, source,
                       ": cannot initialise zlib");
  stream.next_in =
      reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
  stream.avail_in = static_cast<uInt>(compressed.size());
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(out.size());
  const int rc = inflate(&stream, Z_FINISH);
  const size_t produced = stream.total_out;
  inflateEnd(&stream);
  Require<FormatError>(rc == Z_STREAM_END && produced == size, source,
                       ": corrupt deflated data (zlib code ", rc, ", ",
                       produced, " of ", size, " bytes)");
  return out;
}

// Sizes and offset from a zip64 extended-information extra field, for the
// fields the fixed header marks with 0xFFFFFFFF.
void ApplyZip64Extra(const Bytes& bytes, size_t extra_offset,
                     size_t extra_length, uint64_t* uncompressed,
                     uint64_t* compressed, uint64_t* local_offset) {
  size_t pos = extra_offset;
  const size_t end = extra_offset + extra_length;
  while (pos + 4 <= end) {
    const uint16_t id = bytes.At<uint16_t>(pos, "extra field id");
    const uint16_t length = bytes.At<uint16_t>(pos + 2, "extra field length");
    if (id == 0x0001) {
      size_t field = pos + 4;
      for (uint64_t* value : {uncompressed, compressed, local_offset}) {
        if (*value == 0xFFFFFFFFu) {
          *value = bytes.At<uint64_t>(field, "zip64 field");
          field += 8;
        }
      }
    }
    pos += 4 + length;
  }
}

}  // namespace

NpyArray ParseNpy(const std::string& bytes, const std::string& source) {
  Require<FormatError>(
      bytes.size() >= 10 && bytes.compare(0, 6, "\x93NUMPY") == 0, source,
      ": not a .npy array (bad magic)");
  const int major = static_cast<unsigned char>(bytes[6]);
  size_t header_length = 0, header_start = 0;
  if (major == 1) {
    header_length = static_cast<unsigned char>(bytes[8]) |
                    (static_cast<unsigned char>(bytes[9]) << 8);
    header_start = 10;
  } else {
    Require<FormatError>(bytes.size() >= 12, source, ": truncated .npy");
    uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 8, 4);
    header_length = length;
    header_start = 12;
  }
  Require<FormatError>(header_start + header_length <= bytes.size(), source,
                       ": truncated .npy header");
  const std::string header = bytes.substr(header_start, header_length);
  auto value_of = [&](const std::string& key) {
    const size_t at = header.find("'" + key + "'");
    Require<FormatError>(at != std::string::npos, source,
                         ": .npy header has no '", key, "': ", header);
    return header.substr(header.find(':', at) + 1);
  };
  const std::string descr = value_of("descr");
  size_t item_size = 0;
  if (descr.find("'<f8'") != std::string::npos) {
    item_size = 8;
  } else if (descr.find("'<f4'") != std::string::npos) {
    item_size = 4;
  } else {
    throw FormatError(StrCat(source, ": unsupported .npy dtype ",
                             descr.substr(0, descr.find(',')),
                             " (expected little-endian float32 or float64)"));
  }
  Require<FormatError>(value_of("fortran_order").find("False") < 3, source,
                       ": Fortran-ordered .npy arrays are not supported");
  NpyArray array;
  std::string shape = value_of("shape");
  shape =
      shape.substr(shape.find('(') + 1, shape.find(')') - shape.find('(') - 1);
  size_t count = 1;
  size_t pos = 0;
  while (pos < shape.size()) {
    const size_t comma = shape.find(',', pos);
    const std::string dim = shape.substr(pos, comma - pos);
    if (dim.find_first_of("0123456789") != std::string::npos) {
      const size_t value = std::stoul(dim);
      array.shape.push_back(value);
      count *= value;
    }
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  const size_t data_start = header_start + header_length;
  Require<FormatError>(bytes.size() - data_start == count * item_size, source,
                       ": .npy body has ", bytes.size() - data_start,
                       " bytes, the shape needs ", count * item_size);
  array.values.resize(count);
  for (size_t i = 0; i < count; ++i) {
    if (item_size == 8) {
      std::memcpy(&array.values[i], bytes.data() + data_start + 8 * i, 8);
    } else {
      float value;
      std::memcpy(&value, bytes.data() + data_start + 4 * i, 4);
      array.values[i] = value;
    }
  }
  return array;
}

std::map<std::string, NpyArray> ReadNpz(const std::filesystem::path& path) {
  const std::string data = ReadFileToString(path);
  const Bytes bytes(data, path.string());
  // The end-of-central-directory record is in the last 64 KiB + 22 bytes.
  Require<FormatError>(data.size() >= 22, path.string(),
                       ": not a zip/.npz file (too short)");
  size_t eocd = std::string::npos;
  const size_t lowest = data.size() > 65557 ? data.size() - 65557 : 0;
  for (size_t pos = data.size() - 22 + 1; pos-- > lowest;) {
    if (bytes.At<uint32_t>(pos, "signature") == kEndOfCentralDirectory) {
      eocd = pos;
      break;
    }
  }
  Require<FormatError>(eocd != std::string::npos, path.string(),
                       ": not a zip/.npz file (no end of central directory)");
  uint64_t num_entries = bytes.At<uint16_t>(eocd + 10, "entry count");
  uint64_t directory = bytes.At<uint32_t>(eocd + 16, "directory offset");
  if ((num_entries == 0xFFFF || directory == 0xFFFFFFFFu) && eocd >= 20 &&
      bytes.At<uint32_t>(eocd - 20, "zip64 locator") == kZip64EndLocator) {
    const uint64_t zip64 = bytes.At<uint64_t>(eocd - 20 + 8, "zip64 offset");
    Require<FormatError>(bytes.At<uint32_t>(zip64, "zip64 end") == kZip64End,
                         path.string(), ": bad zip64 end record");
    num_entries = bytes.At<uint64_t>(zip64 + 32, "zip64 entry count");
    directory = bytes.At<uint64_t>(zip64 + 48, "zip64 directory offset");
  }

  std::map<std::string, NpyArray> arrays;
  size_t pos = directory;
  for (uint64_t i = 0; i < num_entries; ++i) {
    Require<FormatError>(
        bytes.At<uint32_t>(pos, "central header") == kCentralHeader,
        path.string(), ": bad central directory entry ", i);
    const uint16_t flags = bytes.At<uint16_t>(pos + 8, "flags");
    const uint16_t method = bytes.At<uint16_t>(pos + 10, "method");
    uint64_t compressed = bytes.At<uint32_t>(pos + 20, "compressed size");
    uint64_t uncompressed = bytes.At<uint32_t>(pos + 24, "size");
    const uint16_t name_length = bytes.At<uint16_t>(pos + 28, "name length");
    const uint16_t extra_length = bytes.At<uint16_t>(pos + 30, "extra length");
    const uint16_t comment_length = bytes.At<uint16_t>(pos + 32, "comment");
    uint64_t local = bytes.At<uint32_t>(pos + 42, "local header offset");
    const std::string name = bytes.Slice(pos + 46, name_length, "entry name");
    ApplyZip64Extra(bytes, pos + 46 + name_length, extra_length, &uncompressed,
                    &compressed, &local);
    pos += 46 + name_length + extra_length + comment_length;

    const std::string source = StrCat(path.string(), ": entry ", name);
    Require<FormatError>((flags & 1) == 0, source,
                         ": encrypted entries are not supported");
    Require<FormatError>(
        bytes.At<uint32_t>(local, "local header") == kLocalHeader, source,
        ": bad local header");
    const size_t body = local + 30 +
                        bytes.At<uint16_t>(local + 26, "local name length") +
                        bytes.At<uint16_t>(local + 28, "local extra length");
    Require<FormatError>(
        uncompressed < (uint64_t{1} << 32) && compressed < (uint64_t{1} << 32),
        source, ": entry too large for a camera file");
    const std::string raw = bytes.Slice(body, compressed, "entry data");
    std::string content;
    if (method == kStored) {
      Require<FormatError>(compressed == uncompressed, source,
                           ": stored entry with differing sizes");
      content = raw;
    } else if (method == kDeflated) {
      content = Inflate(raw, uncompressed, source);
    } else {
      throw FormatError(StrCat(source, ": unsupported zip compression method ",
                               method, " (only stored and deflated)"));
    }
    Require<FormatError>(
        static_cast<uint32_t>(
            crc32(0, reinterpret_cast<const Bytef*>(content.data()),
                  static_cast<uInt>(content.size()))) ==
            bytes.At<uint32_t>(
                pos - (46 + name_length + extra_length + comment_length) + 16,
                "crc"),
        source, ": CRC mismatch (corrupt file)");
    std::string key = name;
    if (key.size() > 4 && key.compare(key.size() - 4, 4, ".npy") == 0) {
      key.resize(key.size() - 4);
    }
    arrays[key] = ParseNpy(content, source);
  }
  return arrays;
}

}  // namespace ento3d
