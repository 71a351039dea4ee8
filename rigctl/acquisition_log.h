// acquisition.json, written one shot at a time so that a power cut loses at
// most the shot in flight. The file is always valid JSON of the form
//   {"format": "ento3d-acquisition-1", ..., "records": [
//   {record}
//   ,{record}
//   ]}
// one record per line; a record is added by writing over the closing "]}"
// and syncing. Records are never changed. A torn last line (killed mid-write)
// is dropped, and the file repaired, when it is opened again.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ento3d {

class AcquisitionLog {
 public:
  // Opens folder/acquisition.json, creating it with `header` (an object;
  // "records" is added) when absent. Throws FormatError when the file was
  // not written this way (e.g. by ento3d synth), FileError on I/O errors.
  AcquisitionLog(const std::filesystem::path& folder,
                 const nlohmann::json& header);

  const std::vector<nlohmann::json>& records() const { return records_; }
  // The header fields of the file on disk (without "records").
  const nlohmann::json& header() const { return header_; }
  // True when opening dropped a torn record or restored the closing "]}".
  bool repaired() const { return repaired_; }
  const std::filesystem::path& path() const { return path_; }

  // Appends one record and fsyncs before returning.
  void Append(const nlohmann::json& record);

 private:
  void Rewrite(const std::string& header_line);

  std::filesystem::path path_;
  nlohmann::json header_;
  std::vector<nlohmann::json> records_;
  bool repaired_ = false;
  size_t size_ = 0;  // bytes in the file
};

}  // namespace ento3d
