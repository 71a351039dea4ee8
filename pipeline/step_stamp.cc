#include "pipeline/step_stamp.h"

#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace ento3d {
namespace {

bool IsTemporary(const fs::path& path) {
  return path.filename().string().find(".tmp-") != std::string::npos;
}

void AddFile(const fs::path& folder, const fs::path& file,
             Fingerprints* prints) {
  std::error_code ec;
  if (IsTemporary(file) || !fs::is_regular_file(file, ec)) return;
  FileFingerprint print;
  print.size = fs::file_size(file, ec);
  if (ec) return;
  const auto time = fs::last_write_time(file, ec);
  if (ec) return;
  print.mtime_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                       time.time_since_epoch())
                       .count();
  (*prints)[fs::relative(file, folder, ec).generic_string()] = print;
}

json FingerprintsToJson(const Fingerprints& prints) {
  json out = json::object();
  for (const auto& [path, print] : prints)
    out[path] = {{"size", print.size}, {"mtime_ns", print.mtime_ns}};
  return out;
}

Fingerprints FingerprintsFromJson(const json& in) {
  Fingerprints prints;
  for (const auto& [path, value] : in.items())
    prints[path] = {value.at("size").get<uintmax_t>(),
                    value.at("mtime_ns").get<int64_t>()};
  return prints;
}

std::string FirstDifference(const Fingerprints& old_prints,
                            const Fingerprints& now, const char* what) {
  for (const auto& [path, print] : now) {
    const auto it = old_prints.find(path);
    if (it == old_prints.end()) return StrCat(what, " ", path, " is new");
    if (!(it->second == print)) return StrCat(what, " ", path, " changed");
  }
  for (const auto& [path, print] : old_prints)
    if (!now.count(path)) return StrCat(what, " ", path, " is gone");
  return "";
}

}  // namespace

std::string TextDigest(const std::string& text) {
  uint64_t hash = 14695981039346656037ull;
  for (const unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx",
                static_cast<unsigned long long>(hash));
  return hex;
}

Fingerprints FingerprintPaths(const fs::path& folder,
                              const std::vector<std::string>& paths) {
  Fingerprints prints;
  std::error_code ec;
  for (const std::string& relative : paths) {
    const fs::path path = folder / relative;
    if (fs::is_directory(path, ec)) {
      for (auto it = fs::recursive_directory_iterator(path, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
        AddFile(folder, it->path(), &prints);
    } else {
      AddFile(folder, path, &prints);
    }
  }
  return prints;
}

std::string StampMismatch(const StepStamp& stamp, const StepStamp& current) {
  if (stamp.version != current.version)
    return StrCat("made by ento3d ", stamp.version, ", this is ",
                  current.version);
  if (stamp.commands != current.commands) return "its options changed";
  if (stamp.digests != current.digests) return "the rig changed";
  std::string why = FirstDifference(stamp.inputs, current.inputs, "input");
  if (why.empty())
    why = FirstDifference(stamp.outputs, current.outputs, "output");
  return why;
}

std::string StampToJson(const StepStamp& stamp) {
  const json out = {{"step", stamp.step},
                    {"version", stamp.version},
                    {"commands", stamp.commands},
                    {"seconds", stamp.seconds},
                    {"digests", stamp.digests},
                    {"inputs", FingerprintsToJson(stamp.inputs)},
                    {"outputs", FingerprintsToJson(stamp.outputs)}};
  return out.dump(1) + "\n";
}

StepStamp StampFromJson(const std::string& text, const std::string& source) {
  try {
    const json in = json::parse(text);
    StepStamp stamp;
    stamp.step = in.at("step").get<std::string>();
    stamp.version = in.at("version").get<std::string>();
    stamp.commands =
        in.at("commands").get<std::vector<std::vector<std::string>>>();
    stamp.seconds = in.value("seconds", 0.0);
    stamp.digests = in.at("digests").get<std::map<std::string, std::string>>();
    stamp.inputs = FingerprintsFromJson(in.at("inputs"));
    stamp.outputs = FingerprintsFromJson(in.at("outputs"));
    return stamp;
  } catch (const json::exception& e) {
    throw FormatError(StrCat(source, ": not a step stamp (", e.what(),
                             "); delete it and the step runs again"));
  }
}

fs::path StampPath(const fs::path& folder, const std::string& step) {
  return folder / "logs" / "steps" / (step + ".json");
}

bool ReadStamp(const fs::path& folder, const std::string& step,
               StepStamp* stamp) {
  const fs::path path = StampPath(folder, step);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  try {
    *stamp = StampFromJson(ReadFileToString(path), path.string());
    return true;
  } catch (const Error&) {
    return false;
  }
}

void WriteStamp(const fs::path& folder, const StepStamp& stamp) {
  WriteFileAtomically(StampPath(folder, stamp.step), StampToJson(stamp));
}

}  // namespace ento3d
