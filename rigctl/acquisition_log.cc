#include "rigctl/acquisition_log.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "rigctl/durable_file.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace ento3d {
namespace {

constexpr char kFormat[] = "ento3d-acquisition-1";
constexpr char kTail[] = "]}\n";
constexpr char kRecordsOpen[] = "\"records\": [";

bool EndsWith(const std::string& text, const std::string& end) {
  return text.size() >= end.size() &&
         text.compare(text.size() - end.size(), end.size(), end) == 0;
}

// The header object as the file's first line, opening the records array.
std::string HeaderLine(json header) {
  header.erase("records");
  std::string text = header.dump();  // "{...}"
  text.pop_back();
  if (text.size() > 1) text += ", ";
  return text + kRecordsOpen + "\n";
}

std::string RecordLine(const json& record, bool first) {
  return (first ? "" : ",") + record.dump() + "\n";
}

}  // namespace

AcquisitionLog::AcquisitionLog(const fs::path& folder, const json& header)
    : path_(folder / "acquisition.json") {
  std::error_code ec;
  if (!fs::exists(path_, ec)) {
    header_ = header;
    header_["format"] = kFormat;
    Rewrite(HeaderLine(header_));
    return;
  }
  std::istringstream in(ReadFileToString(path_));
  std::string header_line, line;
  std::getline(in, header_line);
  Require<FormatError>(
      header_line.find(std::string("\"format\":\"") + kFormat) !=
              std::string::npos &&
          EndsWith(header_line, kRecordsOpen),
      path_.string(),
      ": not written by ento3d acquire (its first line lacks \"format\": \"",
      kFormat,
      "\"); acquire into a new folder, or move this file away to start over");
  // The first line without its records: {"format": ..., ...}.
  header_ = json::parse(
      header_line.substr(0, header_line.size() - std::strlen(kRecordsOpen)) +
          "\"records\": null}",
      nullptr, /*allow_exceptions=*/false);
  Require<FormatError>(header_.is_object(), path_.string(),
                       ":1: the header is not valid JSON; move the file away "
                       "to start over");
  header_.erase("records");
  bool closed = false;
  while (std::getline(in, line)) {
    if (line == "]}") {
      closed = true;
      break;
    }
    const std::string body =
        !records_.empty() && !line.empty() && line[0] == ',' ? line.substr(1)
                                                             : line;
    json record = json::parse(body, nullptr, /*allow_exceptions=*/false);
    if (!record.is_object()) break;  // torn by a kill mid-write: dropped
    records_.push_back(std::move(record));
  }
  if (!closed) {
    repaired_ = true;
    Rewrite(header_line + "\n");
  } else {
    size_ = fs::file_size(path_, ec);
  }
}

void AcquisitionLog::Rewrite(const std::string& header_line) {
  std::string text = header_line;
  for (size_t i = 0; i < records_.size(); ++i)
    text += RecordLine(records_[i], i == 0);
  text += kTail;
  WriteFileDurably(path_, text.data(), text.size());
  size_ = text.size();
}

void AcquisitionLog::Append(const json& record) {
  const std::string text = RecordLine(record, records_.empty()) + kTail;
  const int fd = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
  Require<FileError>(fd >= 0, path_.string(), ": cannot open to append (",
                     std::strerror(errno), ")");
  const off_t offset = static_cast<off_t>(size_ - (sizeof(kTail) - 1));
  const ssize_t n = ::pwrite(fd, text.data(), text.size(), offset);
  const bool ok = n == static_cast<ssize_t>(text.size()) && ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  Require<FileError>(ok, path_.string(), ": cannot append a record (",
                     std::strerror(saved),
                     "); check the disk, then resume with --resume");
  size_ = static_cast<size_t>(offset) + text.size();
  records_.push_back(record);
}

}  // namespace ento3d
