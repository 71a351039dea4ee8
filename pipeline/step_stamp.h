// What produced a step's outputs: its inputs' sizes and modification times,
// its outputs' likewise, the exact command it ran and the ento3d version.
// `ento3d run` writes it to logs/steps/STEP.json (atomically) once the step
// succeeded and skips the step while a fresh stamp still matches.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace ento3d {

// A file's identity for staleness: size and modification time.
struct FileFingerprint {
  uintmax_t size = 0;
  int64_t mtime_ns = 0;
  bool operator==(const FileFingerprint& other) const {
    return size == other.size && mtime_ns == other.mtime_ns;
  }
};

// Path (relative to the specimen folder, '/' separated) -> fingerprint of
// every regular file under the given paths (files or folders, recursively);
// missing paths are left out. Temporary files of atomic writes are ignored.
using Fingerprints = std::map<std::string, FileFingerprint>;
Fingerprints FingerprintPaths(const std::filesystem::path& folder,
                              const std::vector<std::string>& paths);

struct StepStamp {
  std::string step;
  std::string version;                             // ento3d version that ran it
  std::vector<std::vector<std::string>> commands;  // argv after `ento3d`
  Fingerprints inputs;
  Fingerprints outputs;
  // Inputs compared by content rather than by file: name -> digest (e.g.
  // "rig" -> the rig sections of rig.yaml, so that editing its pipeline
  // section reruns only the steps whose options changed).
  std::map<std::string, std::string> digests;
  double seconds = 0.0;  // how long it took (for estimates; not compared)
};

// FNV-1a 64-bit digest of `text`, as 16 hex digits (stable across builds).
std::string TextDigest(const std::string& text);

// Why `stamp` does not describe what running now would produce, or "" when
// it does (same version, commands, inputs and outputs as on disk now).
std::string StampMismatch(const StepStamp& stamp, const StepStamp& current);

std::string StampToJson(const StepStamp& stamp);
// Throws FormatError naming `source` when the text is not a stamp.
StepStamp StampFromJson(const std::string& json, const std::string& source);

// FOLDER/logs/steps/STEP.json.
std::filesystem::path StampPath(const std::filesystem::path& folder,
                                const std::string& step);
// Reads the stamp; false when it is missing or unreadable (a step never
// finished, or a stamp from an older format: the step runs again).
bool ReadStamp(const std::filesystem::path& folder, const std::string& step,
               StepStamp* stamp);
void WriteStamp(const std::filesystem::path& folder, const StepStamp& stamp);

}  // namespace ento3d
